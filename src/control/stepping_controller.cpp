// The stabilizer and the stepper behind one controller (stepping_controller.hpp).
#include "legmotion/control/stepping_controller.hpp"

#include <algorithm>
#include <chrono>

#include "legmotion/pattern_generator.hpp"

namespace legmotion {

SteppingController::SteppingController(PatternGenerator& generator, const StabilizerSettings& stabilizer,
                                       const StepperSettings& stepper)
    : stabilizer_(generator, stabilizer), stepper_(generator, stepper) {}

void SteppingController::compute(const ControllerInput& in, GeneratorCorrections& out) {
  stabilizer_.compute(in, out);
  const auto t0 = std::chrono::steady_clock::now();
  stepper_.update(stabilizer_.state().dcm_error);
  stepper_us_ = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  const StepperDecision& d = stepper_.decision();
  SteppingStats& s = stats_;
  s.max_stepper_us = std::max(s.max_stepper_us, stepper_us_);
  s.total_stepper_us += stepper_us_;
  ++s.cycles;
  if (stepper_us_ > 100.0) ++s.cycles_over_100us;
  s.timing_changes += d.timing_calls;
  if (!d.active) return;
  s.max_predicted_error = std::max(s.max_predicted_error, d.predicted_error.norm());
  if (d.step != step_) {  // a new swing: the last one's verdict is in
    step_ = d.step;
    step_crossing_ = false;
  }
  ++s.active_cycles;
  if (d.sent) {
    ++s.landing_changes;
    if (d.landing_status != 0) ++s.refused;
  }
  if (d.retimed) ++s.retimes;
  if (d.clamped) ++s.clamped_cycles;
  if (d.crossing) ++s.crossing_cycles;
  if (d.crossing && !step_crossing_) {
    ++s.crossing_steps;
    s.last_crossing_step = d.step;
  }
  step_crossing_ = step_crossing_ || d.crossing;
}

}  // namespace legmotion
