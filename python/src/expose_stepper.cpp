#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>

#include "expose_common.hpp"
#include "legmotion/control/stepper.hpp"
#include "legmotion/pattern_generator.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::keyword_fields;
using legmotion_python::readable_repr;

void expose_stepper(nb::module_& m) {
  nb::class_<StepperSettings>(m, "StepperSettings", "Push recovery by stepping (docs/push_recovery.md).")
      .def(nb::init<>())
      .def_rw("gravity", &StepperSettings::gravity)
      .def_rw("com_height", &StepperSettings::com_height)
      .def_rw("allow_crossing", &StepperSettings::allow_crossing)
      .def_rw("min_lateral", &StepperSettings::min_lateral)
      .def_rw("max_crossing", &StepperSettings::max_crossing)
      .def_rw("max_forward", &StepperSettings::max_forward)
      .def_rw("max_backward", &StepperSettings::max_backward)
      .def_rw("max_outward", &StepperSettings::max_outward)
      .def_rw("adapt_timing", &StepperSettings::adapt_timing)
      .def_rw("min_single_support", &StepperSettings::min_single_support)
      .def_rw("retime_rate", &StepperSettings::retime_rate)
      .def_rw("dead_band", &StepperSettings::dead_band)
      .def_rw("cop_margin", &StepperSettings::cop_margin)
      .def_rw("max_error_rate", &StepperSettings::max_error_rate)
      .def_rw("max_landing_speed", &StepperSettings::max_landing_speed)
      .def_rw("shift_later_steps", &StepperSettings::shift_later_steps)
      .def(keyword_fields())
      .def("validate", &StepperSettings::validate);

  nb::class_<StepperDecision>(m, "StepperDecision")
      .def_ro("active", &StepperDecision::active)
      .def_ro("step", &StepperDecision::step)
      .def_ro("predicted_error", &StepperDecision::predicted_error)
      .def_ro("landing", &StepperDecision::landing)
      .def_ro("nominal", &StepperDecision::nominal)
      .def_ro("remaining", &StepperDecision::remaining)
      .def_ro("crossing", &StepperDecision::crossing)
      .def_ro("clamped", &StepperDecision::clamped)
      .def_ro("retimed", &StepperDecision::retimed)
      .def_ro("moved_out_of_region", &StepperDecision::moved_out_of_region)
      .def_ro("landing_status", &StepperDecision::landing_status)
      .def_ro("sent", &StepperDecision::sent)
      .def_ro("timing_calls", &StepperDecision::timing_calls)
      .def_ro("frozen", &StepperDecision::frozen)
      .def(readable_repr());

  nb::class_<Stepper>(m, "Stepper", "Capture-point stepping with timing adaptation, crossing allowed or not.")
      .def(nb::init<PatternGenerator&, const StepperSettings&>(), nb::arg("generator"),
           nb::arg("settings") = StepperSettings{}, nb::keep_alive<1, 2>())
      .def("update", &Stepper::update, nb::arg("dcm_error"), nb::rv_policy::reference_internal)
      .def("decision", &Stepper::decision, nb::rv_policy::reference_internal)
      .def_prop_ro("settings", &Stepper::settings)
      .def_prop_ro("omega", &Stepper::omega);
}
