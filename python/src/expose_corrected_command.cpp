#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>

#include "legmotion/control/corrected_command.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::readable_repr;
using legmotion_python::keyword_fields;

void expose_corrected_command(nb::module_& m) {
  nb::class_<GeneratorCorrections>(m, "GeneratorCorrections", "Per-cycle corrections of the command.")
      .def(readable_repr())
      .def(nb::init<>())
      .def("__init__",
           [](GeneratorCorrections* c, const Eigen::Vector3d& waist_offset, const Eigen::Vector2d& support_tilt,
              const Eigen::Vector3d& other_sole_offset, const Eigen::Vector2d& other_sole_tilt) {
             new (c) GeneratorCorrections{waist_offset, support_tilt, other_sole_offset, other_sole_tilt};
           },
           nb::kw_only(), nb::arg("waist_offset") = Eigen::Vector3d::Zero().eval(),
           nb::arg("support_tilt") = Eigen::Vector2d::Zero().eval(),
           nb::arg("other_sole_offset") = Eigen::Vector3d::Zero().eval(),
           nb::arg("other_sole_tilt") = Eigen::Vector2d::Zero().eval())
      .def_rw("waist_offset", &GeneratorCorrections::waist_offset, "[m] world axes")
      .def_rw("support_tilt", &GeneratorCorrections::support_tilt, "[rad] roll, pitch of S")
      .def_rw("other_sole_offset", &GeneratorCorrections::other_sole_offset, "[m] S axes, the other sole (held or swinging)")
      .def_rw("other_sole_tilt", &GeneratorCorrections::other_sole_tilt, "[rad] the other sole (held or swinging)")
      .def("validate", &GeneratorCorrections::validate);

  nb::class_<CommandSettings>(m, "CommandSettings", "Rate limits of the corrections.")
      .def(keyword_fields())
      .def_rw("max_offset_rate", &CommandSettings::max_offset_rate, "[m/s]")
      .def_rw("max_tilt_rate", &CommandSettings::max_tilt_rate, "[rad/s]")
      .def("validate", &CommandSettings::validate);

  nb::class_<CommandOutput>(m, "CommandOutput", "The corrected command of one cycle (world poses from S).")
      .def(readable_repr())
      .def_ro("active", &CommandOutput::active)
      .def_ro("q", &CommandOutput::q)
      .def_ro("qdot", &CommandOutput::qdot)
      .def_prop_ro("waist", [](const CommandOutput& o) { return Eigen::Matrix4d(o.waist.matrix()); })
      .def_prop_ro("left_sole", [](const CommandOutput& o) { return Eigen::Matrix4d(o.sole[0].matrix()); })
      .def_prop_ro("right_sole", [](const CommandOutput& o) { return Eigen::Matrix4d(o.sole[1].matrix()); })
      .def_ro("applied", &CommandOutput::applied)
      .def_ro("min_distance", &CommandOutput::min_distance)
      .def_prop_ro("qp_status", [](const CommandOutput& o) { return std::string(to_string(o.qp_status)); })
      .def_ro("time_us", &CommandOutput::time_us);
}
