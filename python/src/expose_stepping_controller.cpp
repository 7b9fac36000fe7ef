#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>

#include "expose_common.hpp"
#include "legmotion/control/stepping_controller.hpp"
#include "legmotion/pattern_generator.hpp"

namespace nb = nanobind;
using namespace legmotion;

void expose_stepping_controller(nb::module_& m) {
  nb::class_<SteppingStats>(m, "SteppingStats", "What the stepper did over the walk so far.")
      .def_ro("active_cycles", &SteppingStats::active_cycles)
      .def_ro("landing_changes", &SteppingStats::landing_changes)
      .def_ro("refused", &SteppingStats::refused)
      .def_ro("retimes", &SteppingStats::retimes)
      .def_ro("clamped_cycles", &SteppingStats::clamped_cycles)
      .def_ro("crossing_cycles", &SteppingStats::crossing_cycles)
      .def_ro("crossing_steps", &SteppingStats::crossing_steps)
      .def_ro("last_crossing_step", &SteppingStats::last_crossing_step)
      .def_ro("max_stepper_us", &SteppingStats::max_stepper_us)
      .def_ro("total_stepper_us", &SteppingStats::total_stepper_us)
      .def_ro("cycles", &SteppingStats::cycles)
      .def_ro("cycles_over_100us", &SteppingStats::cycles_over_100us)
      .def_ro("timing_changes", &SteppingStats::timing_changes)
      .def_ro("max_predicted_error", &SteppingStats::max_predicted_error)
      .def(legmotion_python::readable_repr());

  nb::class_<SteppingController, Controller>(
      m, "SteppingController",
      "The stabilizer and the stepper behind one controller: push recovery by stepping "
      "(docs/push_recovery.md).")
      .def(nb::init<PatternGenerator&, const StabilizerSettings&, const StepperSettings&>(), nb::arg("generator"),
           nb::arg("stabilizer") = StabilizerSettings{}, nb::arg("stepper") = StepperSettings{},
           nb::keep_alive<1, 2>())
      .def_prop_ro("stabilizer", &SteppingController::stabilizer, nb::rv_policy::reference_internal)
      .def_prop_ro("stepper", &SteppingController::stepper, nb::rv_policy::reference_internal)
      .def_prop_ro("state", [](const SteppingController& c) -> const StabilizerState& { return c.stabilizer().state(); },
                   nb::rv_policy::reference_internal, "the stabilizer's state")
      .def_prop_ro("decision", [](const SteppingController& c) -> const StepperDecision& { return c.stepper().decision(); },
                   nb::rv_policy::reference_internal, "the stepper's last decision")
      .def_prop_ro("stepper_us", &SteppingController::stepper_us)
      .def_prop_ro("stats", &SteppingController::stats, nb::rv_policy::reference_internal);
}
