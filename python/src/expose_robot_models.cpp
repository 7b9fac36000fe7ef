#include <nanobind/nanobind.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>

#include "legmotion/model/robot_model.hpp"
#include "legmotion/model/robot_models.hpp"
#include "legmotion/model/whole_body.hpp"

namespace nb = nanobind;
using namespace legmotion;

void expose_robot_models(nb::module_& m) {
  nb::class_<RobotModels>(m, "RobotModels",
                          "A robot's compiled models (leg kinematics, whole body), built once from its config and "
                          "shared by many PatternGenerators (PatternGenerator(models, settings, ...)); generators "
                          "sharing one run in one thread at a time.")
      .def(nb::init<const RobotConfig&, bool>(), nb::arg("robot"), nb::arg("whole_body") = true)
      .def_prop_ro("config", &RobotModels::config, nb::rv_policy::reference_internal)
      .def_prop_ro("has_whole_body", [](const RobotModels& r) { return static_cast<bool>(r.whole_body()); })
      .def("__repr__", [](const RobotModels& r) {
        return "RobotModels(robot='" + r.config().name + "', whole_body=" + (r.whole_body() ? "True" : "False") + ")";
      });
}
