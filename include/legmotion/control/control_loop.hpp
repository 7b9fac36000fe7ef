// One control cycle of a robot running the pattern generator (Fig. 2 inside a control loop):
//   readings of the previous cycle --> state estimation (BaseEstimator, ContactEstimator)
//   --> Controller --> PatternGenerator::set_corrections --> PatternGenerator::step
//   --> command (joint angles for the servos)
// The generator's state stays the reference: encoders feed only the estimator, nothing resets
// the generator from measurements. Allocation-free per cycle (docs/simulation.md).
#pragma once

#include <Eigen/Core>

#include "legmotion/control/controller.hpp"

namespace legmotion {

class PatternGenerator;

struct ControlLoopSettings {
  BaseEstimatorSettings base;
  ContactSettings contact;
  CommandSettings command;
  void validate() const;
};

/// Time spent in one cycle [us].
struct ControlLoopTimes {
  double estimation = 0, controller = 0, generator = 0, total = 0;
};

class ControlLoop {
 public:
  /// `generator` and `controller` (nullptr: pass-through) must outlive the loop. Enables the
  /// generator's corrected command.
  ControlLoop(PatternGenerator& generator, const ControlLoopSettings& settings = {},
              Controller* controller = nullptr);

  /// Before the first cycle: a reading of the robot standing still (BaseEstimator::calibrate).
  void calibrate(const Sensors& readings);
  /// Estimation only (the readings of a cycle, delivered to the next one).
  const StateEstimate& estimate(const Sensors& readings);
  /// One full cycle: estimate from `readings` (sampled one cycle earlier), controller,
  /// corrections, generator step. Returns the corrected command for the servos.
  const CommandOutput& cycle(const Sensors& readings);

  const StateEstimate& state() const { return state_; }
  const GeneratorCorrections& corrections() const { return corrections_; }
  const ControlLoopTimes& times() const { return times_; }
  const Sensors& last_readings() const { return readings_; }
  PatternGenerator& generator() { return gen_; }

 private:
  PatternGenerator& gen_;
  ControlLoopSettings settings_;
  PassThroughController pass_through_;
  Controller* controller_;
  BaseEstimator base_;
  ContactEstimator contacts_;
  StateEstimate state_;
  GeneratorCorrections corrections_;
  Sensors readings_;
  ControlLoopTimes times_;
  bool started_ = false;
  double last_t_ = 0.0;
  Eigen::Vector3d waist_hist_[3];  // the generator's waist positions, newest first
  int hist_n_ = 0;
};

}  // namespace legmotion
