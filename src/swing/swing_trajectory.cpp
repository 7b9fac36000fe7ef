#include "legmotion/swing/swing_trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace legmotion {

namespace {

bool finite_pose(const Pose2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw);
}

// landing_yaw + 2 pi k nearest to `near` (exactly landing_yaw when k = 0).
double nearest_equivalent(double landing_yaw, double near) {
  const double k = std::round((landing_yaw - near) / (2.0 * M_PI));
  return k == 0.0 ? landing_yaw : landing_yaw - 2.0 * M_PI * k;
}

}  // namespace

void SwingSettings::validate() const {
  if (!std::isfinite(control_period) || control_period <= 0.0)
    throw InvalidArgument("control_period", "must be > 0");
  if (!std::isfinite(t_offset_ratio) || t_offset_ratio <= 0.0 || t_offset_ratio >= 1.0)
    throw InvalidArgument("t_offset_ratio", "must be in (0, 1)");
  if (!std::isfinite(freeze_window_ratio) || freeze_window_ratio < t_offset_ratio ||
      freeze_window_ratio >= 1.0)
    throw InvalidArgument("freeze_window_ratio", "must be in [t_offset_ratio, 1)");
  if (!std::isfinite(foot_margin) || foot_margin < 0.0 || foot_margin > 0.5)
    throw InvalidArgument("foot_margin", "must be between 0 and 0.5 m");
  if (planner != SwingPlanner::Minkowski && planner != SwingPlanner::Straight)
    throw InvalidArgument("planner", "unknown planner");
}

SwingTrajectory::SwingTrajectory(const ConvexPolygon& sole_polygon, const SwingSettings& settings)
    : SwingTrajectory(sole_polygon, sole_polygon, settings) {}

SwingTrajectory::SwingTrajectory(const ConvexPolygon& left_sole, const ConvexPolygon& right_sole,
                                 const SwingSettings& settings)
    : soles_{left_sole, right_sole}, settings_(settings) {
  settings_.validate();
  if (soles_[0].size() < 3 || soles_[1].size() < 3) throw InvalidArgument("sole_polygon", "needs at least 3 vertices");
}

void SwingTrajectory::start(Side swing_side, const Pose2& support, const Pose2& start,
                            const Pose2& landing, double duration, double step_height) {
  const double dt = settings_.control_period;
  if (!std::isfinite(duration) || duration < 0.5 * dt)
    throw InvalidArgument("duration", "must be at least one control period");
  if (!std::isfinite(step_height) || step_height < 0.0)
    throw InvalidArgument("step_height", "must be >= 0");
  if (!finite_pose(support)) throw InvalidArgument("support", "not finite");
  if (!finite_pose(start)) throw InvalidArgument("start", "not finite");
  if (!finite_pose(landing)) throw InvalidArgument("landing", "not finite");

  swing_side_ = swing_side;
  support_ = support;
  landing_ = landing;
  step_height_ = step_height;
  total_ = std::max(1, static_cast<int>(std::lround(duration / dt)));
  done_ = 0;
  offset_ = std::max(1, static_cast<int>(std::lround(settings_.t_offset_ratio * duration / dt)));
  freeze_ = std::max(offset_,
                     static_cast<int>(std::lround(settings_.freeze_window_ratio * duration / dt)));
  active_ = true;
  retimed_ = false;

  x_ = HoffArbibState{start.x, 0.0, 0.0};
  y_ = HoffArbibState{start.y, 0.0, 0.0};
  yaw_ = HoffArbibState{start.yaw, 0.0, 0.0};
  yaw_goal_ = nearest_equivalent(landing.yaw, start.yaw);
  target_ = Eigen::Vector2d(start.x, start.y);
  horizon_ = 0.0;

  half_line_origin_ = Eigen::Vector2d(support.x, support.y);
  half_line_direction_ = outside_direction(other(swing_side), support);
  region_ = legmotion::forbidden_region(support_, landing_.yaw, soles_[index(other(swing_side_))],
                                        soles_[index(swing_side_)], settings_.foot_margin);
  plan_paths();

  reference_ = SwingReference{};
  reference_.position << start.x, start.y, 0.0;
  reference_.yaw = start.yaw;
}

bool SwingTrajectory::set_landing(const Pose2& landing) {
  if (frozen()) return false;
  return correct_landing(landing);
}

bool SwingTrajectory::correct_landing(const Pose2& landing) {
  if (!active_ || !finite_pose(landing)) return false;
  if (landing.yaw != landing_.yaw)
    region_ = legmotion::forbidden_region(support_, landing.yaw, soles_[index(other(swing_side_))],
                                          soles_[index(swing_side_)], settings_.foot_margin);
  landing_ = landing;
  yaw_goal_ = nearest_equivalent(landing.yaw, yaw_.x);
  plan_paths();
  return true;
}

bool SwingTrajectory::set_duration(double duration, double min_remaining) {
  if (!active_ || frozen() || !std::isfinite(duration) || !std::isfinite(min_remaining)) return false;
  const double dt = settings_.control_period;
  const int total = std::max(1, static_cast<int>(std::lround(duration / dt)));
  const int offset = std::max(1, static_cast<int>(std::lround(settings_.t_offset_ratio * total)));
  const int freeze = std::max(offset, static_cast<int>(std::lround(settings_.freeze_window_ratio * total)));
  const int min_left = freeze + std::max(1, static_cast<int>(std::ceil(min_remaining / dt - 1e-9)));
  if (total - done_ < min_left) return false;
  if (total == total_) return true;
  // The phase warp: quintic from (s0, r0, a0) now to (1, (1 - s0) / T, 0) at the new touch-down.
  double s0, r0, a0;
  phase_rates(s0, r0, a0);
  const double T = (total - done_) * dt;
  const double r1 = (1.0 - s0) / T;
  const double e = 1.0 - s0;
  // x(t) = s0 + r0 t + a0 t^2/2 + c3 t^3 + c4 t^4 + c5 t^5 with x(T) = 1, x'(T) = r1, x''(T) = 0:
  const double c3 = (20.0 * e - (8.0 * r1 + 12.0 * r0) * T - 3.0 * a0 * T * T) / (2.0 * T * T * T);
  const double c4 = (-30.0 * e + (14.0 * r1 + 16.0 * r0) * T + 3.0 * a0 * T * T) / (2.0 * T * T * T * T);
  const double c5 = (12.0 * e - 6.0 * (r1 + r0) * T - a0 * T * T) / (2.0 * T * T * T * T * T);
  warp_[0] = s0; warp_[1] = r0; warp_[2] = 0.5 * a0; warp_[3] = c3; warp_[4] = c4; warp_[5] = c5;
  warp_start_ = done_;
  retimed_ = true;
  total_ = total;
  offset_ = offset;
  freeze_ = freeze;
  return true;
}

void SwingTrajectory::phase_rates(double& s, double& ds, double& dds) const {
  if (!retimed_) {
    s = static_cast<double>(done_) / static_cast<double>(total_);
    ds = 1.0 / (total_ * settings_.control_period);
    dds = 0.0;
    return;
  }
  const double t = (done_ - warp_start_) * settings_.control_period;
  const double* c = warp_;
  s = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
  ds = c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])));
  dds = 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]));
}

bool SwingTrajectory::frozen() const { return !active_ || total_ - done_ <= freeze_; }

double SwingTrajectory::remaining() const {
  return active_ ? (total_ - done_) * settings_.control_period : 0.0;
}

double SwingTrajectory::phase() const {
  if (!active_) return 0.0;
  if (!retimed_ || done_ >= total_) return static_cast<double>(done_) / static_cast<double>(total_);
  double s, ds, dds;
  phase_rates(s, ds, dds);
  return std::min(1.0, std::max(0.0, s));
}

void SwingTrajectory::plan_paths() {
  const Eigen::Vector2d goal(landing_.x, landing_.y);
  if (settings_.planner == SwingPlanner::Straight) {
    for (SwingPath& p : paths_) {
      p.clear();
      p.push_back(target_);
      p.push_back(goal);
    }
    chosen_ = 0;
    return;
  }
  shortest_paths(region_, target_, goal, paths_[0], paths_[1]);
  chosen_ = choose_path(paths_[0], paths_[1], half_line_origin_, half_line_direction_);
}

const SwingReference& SwingTrajectory::update() {
  if (!active_ || done_ >= total_) return reference_;
  const double dt = settings_.control_period;
  const int periods_left = total_ - done_;  // >= 1: t_remain = periods_left * dt
  const double t_remain = periods_left * dt;

  // Algorithm 1.
  plan_paths();
  if (periods_left > offset_) {
    // Fraction of the remaining path the target covers this period: 1 / (periods left) at
    // constant speed (Algorithm 1 as printed), or the increment of a minimum-jerk time law
    // sigma(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 over the target's travel time.
    double ratio = 1.0 / static_cast<double>(periods_left - offset_);
    if (settings_.smooth_target) {
      const double n = static_cast<double>(total_ - offset_);
      const auto sigma = [](double tau) { return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau)); };
      const double s0 = sigma(static_cast<double>(done_) / n);
      const double s1 = sigma(static_cast<double>(done_ + 1) / n);
      ratio = s0 < 1.0 ? (s1 - s0) / (1.0 - s0) : 1.0;
    }
    target_ = paths_[chosen_].divide(ratio);
    horizon_ = offset_ * dt;
  } else {
    target_ = Eigen::Vector2d(landing_.x, landing_.y);
    horizon_ = t_remain;
  }
  hoff_arbib_step(horizon_, target_.x(), dt, x_);
  hoff_arbib_step(horizon_, target_.y(), dt, y_);
  hoff_arbib_step(t_remain, yaw_goal_, dt, yaw_);
  ++done_;

  // z = 64 h s^3 (1 - s)^3 and its time derivatives (s = elapsed / duration, or the warp of a
  // re-timed swing: z' = f'(s) s', z'' = f''(s) s'^2 + f'(s) s'').
  double s, rate, srate;
  phase_rates(s, rate, srate);
  if (done_ >= total_) s = 1.0;
  const double u = 1.0 - s;
  const double h = step_height_;
  const double z = 64.0 * h * s * s * s * u * u * u;
  const double df = 192.0 * h * s * s * u * u * (1.0 - 2.0 * s);
  const double dz = df * rate;
  const double ddz =
      384.0 * h * s * u * ((1.0 - 2.0 * s) * (1.0 - 2.0 * s) - s * u) * rate * rate + df * srate;

  reference_.position << x_.x, y_.x, z;
  reference_.velocity << x_.v, y_.v, dz;
  reference_.acceleration << x_.a, y_.a, ddz;
  reference_.yaw = yaw_.x;
  reference_.yaw_rate = yaw_.v;
  reference_.yaw_acc = yaw_.a;
  return reference_;
}

}  // namespace legmotion
