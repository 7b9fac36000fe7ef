// The input of Fig. 2: a sequence of footprints with their timing, changeable at any cycle.
//
// Timeline (shared/spec/scenario-format.md): `initial_double_support`, then for every footstep
// its single support (the foot of `side` swings) followed by its double support, then
// `final_double_support`. Footstep i lands at the end of its single support.
#pragma once

#include <vector>

#include "legmotion/common.hpp"

namespace legmotion {

struct Footstep {
  Side side = Side::Right;   ///< the foot that swings and lands
  Pose2 pose;                ///< requested landing pose of the sole frame (world)
  double single_support = 0.7;  ///< [s]
  double double_support = 0.1;  ///< [s] after the landing
  double step_height = 0.07;    ///< [m]
};

/// Where a time instant falls in the timeline.
struct PhaseInfo {
  enum class Kind { InitialDouble, Single, Double, FinalDouble };
  Kind kind = Kind::InitialDouble;
  int step = -1;          ///< footstep index for Single/Double; -1 initial; size() final
  double t_start = 0.0;   ///< phase start [s]
  double t_end = 0.0;     ///< phase end [s]
  bool single() const { return kind == Kind::Single; }
};

/// Footsteps, their timing and the stance they start from.
/// Phase boundaries are fixed once a footstep is added (landing poses may change, times may not
/// for steps already started). Queries are allocation-free.
class FootstepPlan {
 public:
  FootstepPlan() = default;
  FootstepPlan(const Pose2& start_left, const Pose2& start_right, double initial_double_support,
               double final_double_support);

  /// Appends a footstep; throws InvalidArgument naming the field when invalid
  /// (non-finite pose, non-positive durations, negative height).
  void push_back(const Footstep& step);
  void reserve(std::size_t n) { steps_.reserve(n); starts_.reserve(n); }

  /// Replaces the requested landing pose of step i.
  void set_landing(std::size_t i, const Pose2& pose);

  std::size_t size() const { return steps_.size(); }
  bool empty() const { return steps_.empty(); }
  const Footstep& operator[](std::size_t i) const { return steps_[i]; }
  const Pose2& start(Side s) const { return start_[index(s)]; }

  double initial_double_support() const { return initial_ds_; }
  double final_double_support() const { return final_ds_; }
  /// Start of step i's single support [s].
  double step_start(std::size_t i) const { return starts_[i]; }
  /// Landing time of step i (end of its single support) [s].
  double landing_time(std::size_t i) const { return starts_[i] + steps_[i].single_support; }
  /// End of the whole walk [s].
  double end_time() const;

  /// Phase at time t (t beyond end_time() reports FinalDouble).
  PhaseInfo phase_at(double t) const;

  /// Pose of the foot of side s once steps 0..i-1 have landed (i = 0: the start stance).
  Pose2 foot_before_step(std::size_t i, Side s) const;

 private:
  Pose2 start_[2];
  double initial_ds_ = 1.0;
  double final_ds_ = 1.0;
  std::vector<Footstep> steps_;
  std::vector<double> starts_;
};

}  // namespace legmotion
