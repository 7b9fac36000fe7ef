#include "legmotion/footstep_plan.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "legmotion/input_bounds.hpp"

namespace legmotion {

namespace {
void require_finite(double v, const std::string& field) {
  if (!std::isfinite(v)) throw InvalidArgument(field, "must be a finite number");
}
void require_positive(double v, const std::string& field) {
  require_finite(v, field);
  if (v <= 0.0) throw InvalidArgument(field, "must be positive");
}
// The scenario's bounds (input_bounds.hpp): |x|, |y| <= 1e4 m, |yaw| <= 2 pi (360 deg).
bool pose_in_bounds(const Pose2& p) {
  return std::abs(p.x) <= bounds::kMaxCoordinate && std::abs(p.y) <= bounds::kMaxCoordinate &&
         std::abs(p.yaw) <= bounds::kMaxYaw * (1.0 + 1e-12);  // NaN fails every comparison
}
// field: the prefix of the pose's keys ("footsteps[3]." for footsteps[3].x).
void require_pose(const Pose2& p, const std::string& field) {
  require_finite(p.x, field + "x");
  require_finite(p.y, field + "y");
  require_finite(p.yaw, field + "yaw");
  if (!(std::abs(p.x) <= bounds::kMaxCoordinate)) throw InvalidArgument(field + "x", "must be within +-1e4 m");
  if (!(std::abs(p.y) <= bounds::kMaxCoordinate)) throw InvalidArgument(field + "y", "must be within +-1e4 m");
  if (!pose_in_bounds(p)) throw InvalidArgument(field + "yaw", "must be within +-2 pi rad (360 deg)");
}
// Durations: positive (the plan rounds them to whole periods) and at most the scenario's 60 s.
void require_duration(double v, const std::string& field, double max = bounds::kMaxPhase) {
  require_positive(v, field);
  if (v > max) throw InvalidArgument(field, "must be at most " + std::to_string(static_cast<int>(max)) + " s");
}
// step_field, pose_field: the prefixes of the footstep's and of its pose's keys.
void check_footstep(const Footstep& step, const std::string& step_field, const std::string& pose_field) {
  require_pose(step.pose, pose_field);
  require_duration(step.single_support, step_field + "single_support", bounds::kMaxSingleSupport);
  require_duration(step.double_support, step_field + "double_support");
  require_finite(step.step_height, step_field + "step_height");
  if (step.step_height < 0.0 || step.step_height > bounds::kMaxStepHeight)
    throw InvalidArgument(step_field + "step_height", "must be between 0 and 0.3 m");
}
}  // namespace

void Footstep::validate() const { check_footstep(*this, "", "pose."); }

FootstepPlan::FootstepPlan(const Pose2& start_left, const Pose2& start_right,
                           double initial_double_support, double final_double_support,
                           double control_period) {
  require_pose(start_left, "start.left.");
  require_pose(start_right, "start.right.");
  require_duration(initial_double_support, "initial_double_support");
  require_duration(final_double_support, "final_double_support");
  require_finite(control_period, "control_period");
  if (control_period < 0.0) throw InvalidArgument("control_period", "must be >= 0 (0: durations not rounded)");
  dt_ = control_period;
  start_[0] = start_left;
  start_[1] = start_right;
  initial_ = round(initial_double_support);
  final_ = round(final_double_support);
  end_period_ = initial_.periods;
}

RoundedDuration FootstepPlan::round(double requested) const {
  RoundedDuration r;
  r.requested = requested;
  if (dt_ <= 0.0) {
    r.used = requested;
    return r;
  }
  const double n = std::round(requested / dt_);
  if (!(n < 1e15)) throw InvalidArgument("control_period", "durations span too many control periods");
  r.periods = std::max(1L, static_cast<long>(n));
  r.used = static_cast<double>(r.periods) * dt_;
  return r;
}

void FootstepPlan::push_back(const Footstep& step) {
  const std::string f = "footsteps[" + std::to_string(steps_.size()) + "]";
  check_footstep(step, f + ".", f + ".");
  StepTiming timing;
  timing.single_support = round(step.single_support);
  timing.double_support = round(step.double_support);
  Footstep used = step;
  used.single_support = timing.single_support.used;
  used.double_support = timing.double_support.used;
  const double t0 = steps_.empty() ? initial_.used : landings_.back() + steps_.back().double_support;
  const long k0 = end_period_;
  const long k1 = k0 + timing.single_support.periods;
  end_period_ = k1 + timing.double_support.periods;
  steps_.push_back(used);
  starts_.push_back(at_period(k0, t0));
  landings_.push_back(at_period(k1, t0 + used.single_support));
  timing_.push_back(timing);
}

void FootstepPlan::set_landing(std::size_t i, const Pose2& pose) {
  // Called every cycle by the landing modification: no string is built unless it fails.
  if (i >= steps_.size() || !pose_in_bounds(pose)) {
    const std::string f = "footsteps[" + std::to_string(i) + "]";
    if (i >= steps_.size()) throw InvalidArgument(f, "no such footstep");
    require_pose(pose, f + ".");
  }
  steps_[i].pose = pose;
}

void FootstepPlan::set_timing(std::size_t i, double single_support, double double_support) {
  // May run every cycle (a stepper re-timing its step): no string is built unless it fails.
  if (i >= steps_.size() || !(single_support > 0.0 && single_support <= bounds::kMaxSingleSupport) ||
      !(double_support > 0.0 && double_support <= bounds::kMaxPhase)) {
    const std::string f = "footsteps[" + std::to_string(i) + "]";
    if (i >= steps_.size()) throw InvalidArgument(f, "no such footstep");
    require_duration(single_support, f + ".single_support", bounds::kMaxSingleSupport);
    require_duration(double_support, f + ".double_support");
  }
  StepTiming timing;
  timing.single_support = round(single_support);
  timing.double_support = round(double_support);
  timing_[i] = timing;
  steps_[i].single_support = timing.single_support.used;
  steps_[i].double_support = timing.double_support.used;
  // Recompute the timeline from step i on, exactly as push_back built it.
  long k = dt_ > 0.0 ? std::lround(starts_[i] / dt_) : 0;
  double t = starts_[i];
  for (std::size_t j = i; j < steps_.size(); ++j) {
    if (j > i) {
      t = landings_[j - 1] + steps_[j - 1].double_support;
      starts_[j] = at_period(k, t);
    }
    k += timing_[j].single_support.periods;
    landings_[j] = at_period(k, starts_[j] + steps_[j].single_support);
    k += timing_[j].double_support.periods;
  }
  if (dt_ > 0.0) end_period_ = k;
}

double FootstepPlan::end_time() const {
  if (dt_ > 0.0) return at_period(end_period_ + final_.periods, 0.0);
  if (steps_.empty()) return initial_.used + final_.used;
  return landing_time(steps_.size() - 1) + steps_.back().double_support + final_.used;
}

PhaseInfo FootstepPlan::phase_at(double t) const {
  PhaseInfo p;
  const double initial_end = initial_.used;
  if (t < initial_end || steps_.empty()) {
    if (steps_.empty() && t >= initial_end) {
      p.kind = PhaseInfo::Kind::FinalDouble;
      p.step = 0;
      p.t_start = initial_end;
      p.t_end = end_time();
      return p;
    }
    p.kind = PhaseInfo::Kind::InitialDouble;
    p.step = -1;
    p.t_start = 0.0;
    p.t_end = initial_end;
    return p;
  }
  // Binary search for the last step that started at or before t.
  std::size_t lo = 0, hi = steps_.size();
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (starts_[mid] <= t) lo = mid; else hi = mid;
  }
  const double land = landing_time(lo);
  const double ds_end = lo + 1 < steps_.size() ? starts_[lo + 1] : at_period(end_period_, land + steps_[lo].double_support);
  if (t < land) {
    p.kind = PhaseInfo::Kind::Single;
    p.step = static_cast<int>(lo);
    p.t_start = starts_[lo];
    p.t_end = land;
  } else if (t < ds_end || lo + 1 < steps_.size()) {
    p.kind = PhaseInfo::Kind::Double;
    p.step = static_cast<int>(lo);
    p.t_start = land;
    p.t_end = ds_end;
    if (t >= ds_end) {  // only reached through rounding at the boundary of the next step
      p.kind = PhaseInfo::Kind::Single;
      p.step = static_cast<int>(lo + 1);
      p.t_start = starts_[lo + 1];
      p.t_end = landing_time(lo + 1);
    }
  } else {
    p.kind = PhaseInfo::Kind::FinalDouble;
    p.step = static_cast<int>(steps_.size());
    p.t_start = ds_end;
    p.t_end = end_time();
  }
  return p;
}

Pose2 FootstepPlan::foot_before_step(std::size_t i, Side s) const {
  if (i > steps_.size()) i = steps_.size();
  for (std::size_t k = i; k-- > 0;) {
    if (steps_[k].side == s) return steps_[k].pose;
  }
  return start_[index(s)];
}

}  // namespace legmotion
