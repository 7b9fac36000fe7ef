// Push recovery in the closed loop (docs/push_recovery.md): the walking stabilizer (stabilizer.hpp)
// and the stepper (stepper.hpp) behind one Controller. Per cycle, before the generator's step:
//   1. the stabilizer computes its corrections and its DCM error e = xi - xi_ref (measured);
//   2. the stepper turns e into the swinging step's landing and timing and the later landings,
//      sent to the generator (change_footstep, change_remaining_swing); the generator's landing
//      prediction (issue 13) checks each changed landing at once, and the stepper reads back what
//      it predicts (the landing actually reachable) in the next cycle.
// The stabilizer's desired ZMP already follows the new landings from the next cycle on (it reads
// the generator's reference). Allocation-free; the stepper's own work is timed (stepper_us).
#pragma once

#include "legmotion/control/stabilizer.hpp"
#include "legmotion/control/stepper.hpp"

namespace legmotion {

/// What the stepper did over the walk so far (the run's report).
struct SteppingStats {
  long active_cycles = 0;       ///< cycles in which a step swung and the stepper acted on it
  long landing_changes = 0;     ///< landing changes of the swinging step sent
  long refused = 0;             ///< ... that the generator refused (Frozen, AlreadyLanded)
  long retimes = 0;             ///< cycles in which the remaining swing was shortened
  long clamped_cycles = 0;      ///< cycles in which the landing was clamped into the bounds
  long crossing_cycles = 0;     ///< cycles whose commanded landing was a crossing one
  int crossing_steps = 0;       ///< steps with a crossing landing commanded in some cycle
  int last_crossing_step = -1;  ///< the last of them
  double max_stepper_us = 0.0;  ///< the stepper's own work, worst cycle [us]
  double total_stepper_us = 0.0;  ///< ... summed over the walk (mean: / cycles)
  long cycles = 0;
  long cycles_over_100us = 0;  ///< cycles whose stepper work took more than 100 us
  long timing_changes = 0;     ///< change_timing calls sent (each re-plans the COG preview)
  double max_predicted_error = 0.0;  ///< the largest |e exp(omega T)| seen [m]
};

class SteppingController final : public Controller {
 public:
  /// `generator` must outlive the controller (the stepper changes its footsteps).
  SteppingController(PatternGenerator& generator, const StabilizerSettings& stabilizer = {},
                     const StepperSettings& stepper = {});
  void compute(const ControllerInput& in, GeneratorCorrections& out) override;
  const char* name() const override { return "stepper"; }
  const Stabilizer& stabilizer() const { return stabilizer_; }
  const Stepper& stepper() const { return stepper_; }
  /// The stepper's own work in the last cycle [us] (the look-ahead runs it requests are the
  /// generator's, timed in its lookahead stage).
  double stepper_us() const { return stepper_us_; }
  const SteppingStats& stats() const { return stats_; }

 private:
  Stabilizer stabilizer_;
  Stepper stepper_;
  double stepper_us_ = 0.0;
  SteppingStats stats_;
  int step_ = -1;
  bool step_crossing_ = false;
};

}  // namespace legmotion
