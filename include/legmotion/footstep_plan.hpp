// The input of Fig. 2: a sequence of footprints with their timing, changeable at any cycle.
//
// Timeline (shared/spec/scenario-format.md): `initial_double_support`, then for every footstep
// its single support (the foot of `side` swings) followed by its double support, then
// `final_double_support`. Footstep i lands at the end of its single support.
//
// With a control period dt > 0 every duration is rounded to a whole number of periods when it
// is read, n = max(1, round(d / dt)), and used as n dt: every phase boundary is then a multiple
// of dt, exactly the time k dt of a control cycle (computed as k * dt, like the generator's
// clock), so the COG generator, the swing generator and the touch-down all see the same times.
// The minimum is one period (a phase must hold at least one cycle for its start and end to be
// distinct cycles); a single support of one period is valid timing but no swing leg follows it,
// which the generator reports as a failed landing. requested vs used: timing(i). dt = 0: the
// durations are used as given (standalone use of the COG generator on continuous time).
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
  /// Throws InvalidArgument naming the field (pose.x, single_support, ...) unless the pose is
  /// within the scenario's bounds (|x|, |y| <= 1e4 m, |yaw| <= 2 pi; input_bounds.hpp), both
  /// durations in (0, 60] s and the height in [0, 0.3] m. FootstepPlan::push_back checks the same.
  void validate() const;
};

/// A duration as requested and as used (rounded to whole control periods).
struct RoundedDuration {
  double requested = 0.0;  ///< [s]
  double used = 0.0;       ///< [s] periods * dt (= requested when the plan does not round)
  long periods = 0;        ///< whole control periods (0 when the plan does not round)
  bool rounded() const { return used != requested; }
};

/// The timing of one footstep, requested vs used.
struct StepTiming {
  RoundedDuration single_support;
  RoundedDuration double_support;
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
  /// control_period > 0: durations are rounded to whole periods (see above); 0: used as given.
  FootstepPlan(const Pose2& start_left, const Pose2& start_right, double initial_double_support,
               double final_double_support, double control_period = 0.0);

  /// Appends a footstep, its durations rounded; throws InvalidArgument naming the field when
  /// invalid (non-finite pose, non-positive durations, negative height). operator[] returns the
  /// footstep with the durations used.
  void push_back(const Footstep& step);
  void reserve(std::size_t n) {
    steps_.reserve(n);
    starts_.reserve(n);
    landings_.reserve(n);
    timing_.reserve(n);
  }

  /// Replaces the requested landing pose of step i.
  void set_landing(std::size_t i, const Pose2& pose);

  /// Re-times step i during a walk: its single and double support become the given durations
  /// (rounded as in push_back; requested vs used in timing(i)); its start stays where it is and
  /// every later step moves by the difference, keeping its own durations. Allocation-free.
  /// The caller decides whether the change is still possible (PatternGenerator::change_timing);
  /// this only validates the numbers and throws InvalidArgument naming the field.
  void set_timing(std::size_t i, double single_support, double double_support);

  std::size_t size() const { return steps_.size(); }
  bool empty() const { return steps_.empty(); }
  const Footstep& operator[](std::size_t i) const { return steps_[i]; }
  const Pose2& start(Side s) const { return start_[index(s)]; }

  double control_period() const { return dt_; }
  double initial_double_support() const { return initial_.used; }
  double final_double_support() const { return final_.used; }
  /// Requested vs used durations (the rounding to whole control periods).
  const StepTiming& timing(std::size_t i) const { return timing_[i]; }
  const RoundedDuration& initial_timing() const { return initial_; }
  const RoundedDuration& final_timing() const { return final_; }
  /// Start of step i's single support [s].
  double step_start(std::size_t i) const { return starts_[i]; }
  /// Landing time of step i (end of its single support) [s].
  double landing_time(std::size_t i) const { return landings_[i]; }
  /// End of the whole walk [s].
  double end_time() const;

  /// Phase at time t (t beyond end_time() reports FinalDouble).
  PhaseInfo phase_at(double t) const;

  /// Pose of the foot of side s once steps 0..i-1 have landed (i = 0: the start stance).
  Pose2 foot_before_step(std::size_t i, Side s) const;

 private:
  RoundedDuration round(double requested) const;
  double at_period(long k, double fallback) const { return dt_ > 0.0 ? static_cast<double>(k) * dt_ : fallback; }

  Pose2 start_[2];
  double dt_ = 0.0;
  RoundedDuration initial_{1.0, 1.0, 0};
  RoundedDuration final_{1.0, 1.0, 0};
  std::vector<Footstep> steps_;
  std::vector<double> starts_;    // [s]
  std::vector<double> landings_;  // [s]
  std::vector<StepTiming> timing_;
  long end_period_ = 0;           // periods up to the start of the next footstep (rounding plans)
};

}  // namespace legmotion
