#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>

#include "legmotion/control/control_loop.hpp"
#include "legmotion/pattern_generator.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::readable_repr;
using legmotion_python::keyword_fields;

void expose_control_loop(nb::module_& m) {
  nb::class_<ControlLoopSettings>(m, "ControlLoopSettings")
      .def(keyword_fields())
      .def_rw("base", &ControlLoopSettings::base)
      .def_rw("contact", &ControlLoopSettings::contact)
      .def_rw("command", &ControlLoopSettings::command)
      .def("validate", &ControlLoopSettings::validate);

  nb::class_<ControlLoopTimes>(m, "ControlLoopTimes", "[us]")
      .def(readable_repr())
      .def_ro("estimation", &ControlLoopTimes::estimation)
      .def_ro("controller", &ControlLoopTimes::controller)
      .def_ro("generator", &ControlLoopTimes::generator)
      .def_ro("total", &ControlLoopTimes::total);

  nb::class_<ControlLoop>(m, "ControlLoop",
                          "Readings -> estimation -> controller -> corrections -> generator step.")
      .def(nb::init<PatternGenerator&, const ControlLoopSettings&, Controller*>(), nb::arg("generator"),
           nb::arg("settings") = ControlLoopSettings{}, nb::arg("controller") = nullptr, nb::keep_alive<1, 2>(),
           nb::keep_alive<1, 4>())
      .def("calibrate", &ControlLoop::calibrate, nb::arg("readings"))
      .def("estimate", &ControlLoop::estimate, nb::arg("readings"), nb::rv_policy::reference_internal)
      .def("cycle", &ControlLoop::cycle, nb::arg("readings"), nb::rv_policy::reference_internal)
      .def("state", &ControlLoop::state, nb::rv_policy::reference_internal)
      .def("corrections", &ControlLoop::corrections, nb::rv_policy::reference_internal)
      .def("times", &ControlLoop::times, nb::rv_policy::reference_internal);
}
