#include "legmotion/cog/cog_generator.hpp"

#include <cmath>

namespace legmotion {

namespace {
void require_finite(const Eigen::Vector3d& v, const char* field) {
  if (!v.allFinite()) throw InvalidArgument(field, "must be finite");
}

const FootstepPlan* require_plan(const FootstepPlan* plan) {
  if (plan == nullptr) throw InvalidArgument("plan", "must not be null");
  return plan;
}

const CogSettings& validated(const CogSettings& s) {
  s.validate();
  return s;
}

/// Angular mean of two yaws (the bisector of the smaller angle between them).
double mean_yaw(double a, double b) { return a + 0.5 * wrap_angle(b - a); }
}  // namespace

CogGenerator::CogGenerator(const FootstepPlan* plan, const CogSettings& settings,
                           const Eigen::Vector3d& initial_com,
                           const Eigen::Vector3d& waist_offset, double initial_waist_yaw,
                           const ZmpPoints& zmp_points)
    : plan_(require_plan(plan)),
      settings_(validated(settings)),
      zmp_(plan, zmp_points),
      preview_(settings_),
      com_z_(initial_com.z()),
      waist_offset_(waist_offset),
      yaw_(initial_waist_yaw) {
  require_finite(initial_com, "initial_com");
  require_finite(waist_offset, "waist_offset");
  if (!std::isfinite(initial_waist_yaw))
    throw InvalidArgument("initial_waist_yaw", "must be a finite number");
  if (std::abs(initial_com.z() - settings_.com_height) > 1e-6)
    throw InvalidArgument("initial_com.z", "must equal com_height (" +
                                               std::to_string(settings_.com_height) +
                                               "), the height of the cart-table model");
  preview_.reset(initial_com.head<2>(), zmp_.at(0.0));
  notify_plan_changed();
}

CogGenerator::CogGenerator(const CogGenerator& other, const FootstepPlan* plan)
    : plan_(require_plan(plan)),
      settings_(other.settings_),
      zmp_(plan, other.zmp_.points()),
      preview_(other.preview_),
      com_z_(other.com_z_),
      waist_offset_(other.waist_offset_),
      cycle_(other.cycle_),
      shift_pending_(other.shift_pending_),
      shift_com_(other.shift_com_),
      shift_velocity_(other.shift_velocity_),
      shift_gain_(other.shift_gain_),
      yaw_(other.yaw_),
      yaw_rate_(other.yaw_rate_),
      yaw_acc_(other.yaw_acc_),
      state_(other.state_),
      waist_(other.waist_) {}

void CogGenerator::copy_state(const CogGenerator& other) {
  preview_.copy_state(other.preview_);
  cycle_ = other.cycle_;
  yaw_ = other.yaw_;
  yaw_rate_ = other.yaw_rate_;
  yaw_acc_ = other.yaw_acc_;
  state_ = other.state_;
  waist_ = other.waist_;
  shift_pending_ = other.shift_pending_;
  shift_com_ = other.shift_com_;
  shift_velocity_ = other.shift_velocity_;
  shift_gain_ = other.shift_gain_;
}

void CogGenerator::notify_plan_changed() {
  const int n = preview_.preview_length();
  for (int j = 0; j <= n; ++j) preview_.set_reference(j, zmp_.at(sample_time(cycle_ + j)));
  refresh_outputs();
}

void CogGenerator::shift_toward(const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity,
                                double time_constant) {
  if (!(std::isfinite(time_constant) && time_constant >= 0.5 && time_constant <= 1e6))
    throw InvalidArgument("time_constant", "must be between 0.5 s and 1e6 s");
  if (!com.allFinite()) throw InvalidArgument("com", "must be finite");
  if (!com_velocity.allFinite()) throw InvalidArgument("com_velocity", "must be finite");
  shift_com_ = com;
  shift_velocity_ = com_velocity;
  shift_gain_ = 1.0 - std::exp(-settings_.control_period / time_constant);
  shift_pending_ = true;
}

void CogGenerator::update() {
  const int n = preview_.preview_length();
  if (shift_pending_) {
    PreviewControl::AxesState delta = PreviewControl::AxesState::Zero();
    const PreviewControl::AxesState& x = preview_.state();
    delta.row(0) = shift_gain_ * (shift_com_.transpose() - x.row(0));
    delta.row(1) = shift_gain_ * (shift_velocity_.transpose() - x.row(1));
    preview_.shift_state(delta);
    shift_pending_ = false;
  }
  update_yaw();
  preview_.update(zmp_.at(sample_time(cycle_ + 1 + n)));
  ++cycle_;
  refresh_outputs();
}

void CogGenerator::update_yaw() {
  const double dt = settings_.control_period;
  const double t = time();
  const PhaseInfo ph = plan_->phase_at(t);
  if (!ph.single()) {
    yaw_rate_ = 0.0;
    yaw_acc_ = 0.0;
    return;
  }
  const std::size_t i = static_cast<std::size_t>(ph.step);
  const Footstep& step = (*plan_)[i];
  const double support_yaw = plan_->foot_before_step(i, other(step.side)).yaw;
  const double goal = mean_yaw(support_yaw, step.pose.yaw);
  const double target = yaw_ + wrap_angle(goal - yaw_);
  const double T = ph.t_end - t;
  if (T <= dt * (1.0 + 1e-9)) {  // the landing falls within this period
    yaw_ = target;
    yaw_rate_ = 0.0;
    yaw_acc_ = 0.0;
    return;
  }
  // Quintic from (yaw, rate, acc) now to (target, 0, 0) at the landing, evaluated at dt.
  const double d = target - yaw_, v0 = yaw_rate_, a0 = yaw_acc_;
  const double c3 = (20.0 * d - 12.0 * v0 * T - 3.0 * a0 * T * T) / (2.0 * T * T * T);
  const double c4 = (-30.0 * d + 16.0 * v0 * T + 3.0 * a0 * T * T) / (2.0 * T * T * T * T);
  const double c5 = (12.0 * d - 6.0 * v0 * T - a0 * T * T) / (2.0 * T * T * T * T * T);
  const double s = dt;
  yaw_ += v0 * s + 0.5 * a0 * s * s + c3 * s * s * s + c4 * s * s * s * s + c5 * s * s * s * s * s;
  yaw_rate_ = v0 + a0 * s + 3.0 * c3 * s * s + 4.0 * c4 * s * s * s + 5.0 * c5 * s * s * s * s;
  yaw_acc_ = a0 + 6.0 * c3 * s + 12.0 * c4 * s * s + 20.0 * c5 * s * s * s;
}

void CogGenerator::refresh_outputs() {
  const PreviewControl::AxesState& x = preview_.state();
  state_.position << x(0, 0), x(0, 1), com_z_;
  state_.velocity << x(1, 0), x(1, 1), 0.0;
  state_.acceleration << x(2, 0), x(2, 1), 0.0;
  state_.zmp_ref = preview_.zmp();
  state_.zmp_plan = preview_.reference(0);

  const double c = std::cos(yaw_), s = std::sin(yaw_);
  const Eigen::Vector3d offset(c * waist_offset_.x() - s * waist_offset_.y(),
                               s * waist_offset_.x() + c * waist_offset_.y(), waist_offset_.z());
  waist_.position = state_.position + offset;
  waist_.velocity = state_.velocity + yaw_rate_ * Eigen::Vector3d(-offset.y(), offset.x(), 0.0);
  waist_.yaw = yaw_;
  waist_.yaw_rate = yaw_rate_;
}

}  // namespace legmotion
