#include "legmotion/cog/zmp_reference.hpp"

#include <algorithm>
#include <cmath>

namespace legmotion {

namespace {
Eigen::Vector2d transfer(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double t, double t_a,
                         double t_b) {
  return a + ZmpReference::transfer_profile((t - t_a) / (t_b - t_a)) * (b - a);
}
}  // namespace

ZmpReference::ZmpReference(const FootstepPlan* plan, const ZmpPoints& points) : plan_(plan), points_(points) {
  if (plan == nullptr) throw InvalidArgument("plan", "must not be null");
  if (!points.point[0].allFinite() || !points.point[1].allFinite())
    throw InvalidArgument("zmp_point", "must be finite");
}

Eigen::Vector2d ZmpReference::point_of(const Pose2& sole, Side s) const {
  const Eigen::Vector2d& z = points_.point[index(s)];
  const double c = std::cos(sole.yaw), sn = std::sin(sole.yaw);
  return Eigen::Vector2d(sole.x + c * z.x() - sn * z.y(), sole.y + sn * z.x() + c * z.y());
}

double ZmpReference::transfer_profile(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

Eigen::Vector2d ZmpReference::start_center() const {
  return 0.5 * (point_of(plan_->start(Side::Left), Side::Left) + point_of(plan_->start(Side::Right), Side::Right));
}

Eigen::Vector2d ZmpReference::final_center() const {
  const std::size_t n = plan_->size();
  return 0.5 * (point_of(plan_->foot_before_step(n, Side::Left), Side::Left) +
                point_of(plan_->foot_before_step(n, Side::Right), Side::Right));
}

Eigen::Vector2d ZmpReference::support_position(std::size_t i) const {
  const Side support = other((*plan_)[i].side);
  return point_of(plan_->foot_before_step(i, support), support);
}

Eigen::Vector2d ZmpReference::at(double t) const {
  const FootstepPlan& plan = *plan_;
  if (plan.empty()) return start_center();
  const std::size_t n = plan.size();
  const PhaseInfo ph = plan.phase_at(t);
  switch (ph.kind) {
    case PhaseInfo::Kind::InitialDouble: {
      const double t_half = 0.5 * ph.t_end;
      if (t < t_half) return start_center();
      return transfer(start_center(), support_position(0), t, t_half, ph.t_end);
    }
    case PhaseInfo::Kind::Single:
      return support_position(static_cast<std::size_t>(ph.step));
    case PhaseInfo::Kind::Double: {
      const std::size_t i = static_cast<std::size_t>(ph.step);
      const Eigen::Vector2d to = i + 1 < n ? support_position(i + 1) : final_center();
      return transfer(support_position(i), to, t, ph.t_start, ph.t_end);
    }
    case PhaseInfo::Kind::FinalDouble:
      return final_center();
  }
  return final_center();
}

}  // namespace legmotion
