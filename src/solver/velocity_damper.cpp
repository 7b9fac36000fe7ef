#include "legmotion/solver/velocity_damper.hpp"

#include <algorithm>
#include <cmath>

namespace legmotion {

namespace {
bool positive_finite(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

void SphereDamperParameters::validate() const {
  if (!std::isfinite(safety_distance) || safety_distance < 0.0)
    throw InvalidArgument("safety_distance", "must be finite and >= 0");
  if (!std::isfinite(interaction_distance) || interaction_distance <= safety_distance)
    throw InvalidArgument("interaction_distance", "must be finite and larger than safety_distance");
  if (!positive_finite(damping)) throw InvalidArgument("damping", "must be finite and > 0");
}

void JointDamperParameters::validate() const {
  if (!std::isfinite(safety) || safety < 0.0) throw InvalidArgument("joint_safety", "must be finite and >= 0");
  if (!std::isfinite(influence) || influence <= safety)
    throw InvalidArgument("joint_influence", "must be finite and larger than joint_safety");
  if (!positive_finite(damping)) throw InvalidArgument("joint_damping", "must be finite and > 0");
}

SpherePairDamper sphere_pair_damper(const Eigen::Vector3d& center_1, double radius_1,
                                    const Eigen::Ref<const Matrix3x12, 0, Eigen::OuterStride<>>& jacobian_1,
                                    const Eigen::Vector3d& center_2, double radius_2,
                                    const Eigen::Ref<const Matrix3x12, 0, Eigen::OuterStride<>>& jacobian_2,
                                    const SphereDamperParameters& p, const Eigen::Vector3d& fallback_normal) {
  SpherePairDamper out;
  const Eigen::Vector3d delta = center_1 - center_2;
  const double gap = delta.norm();
  // Below 1e-9 m the direction is rounding noise; the row would still be finite, but meaningless.
  if (gap > 1e-9) {
    out.normal = delta / gap;
  } else {
    out.normal = fallback_normal;
    out.used_fallback_normal = true;
  }
  out.distance = gap - radius_1 - radius_2;
  out.row.noalias() = out.normal.transpose() * (jacobian_1 - jacobian_2);
  out.active = out.distance < p.interaction_distance;
  out.bound = out.active ? -p.damping * (out.distance - p.safety_distance) /
                               (p.interaction_distance - p.safety_distance)
                         : -kInactiveBound;
  return out;
}

JointVelocityBounds joint_velocity_bounds(double q, double lower_limit, double upper_limit, double velocity_limit,
                                          const JointDamperParameters& p) {
  const double rate = p.damping / (p.influence - p.safety);
  JointVelocityBounds b;
  b.upper = std::min(velocity_limit, rate * ((upper_limit - q) - p.safety));
  b.lower = std::max(-velocity_limit, -rate * ((q - lower_limit) - p.safety));
  return b;
}

void joint_velocity_bounds(const Vector12& q, const Vector12& lower_limits, const Vector12& upper_limits,
                           const Vector12& velocity_limits, const JointDamperParameters& p, Vector12& lower,
                           Vector12& upper) {
  for (int j = 0; j < kLegDofs; ++j) {
    const JointVelocityBounds b = joint_velocity_bounds(q[j], lower_limits[j], upper_limits[j], velocity_limits[j], p);
    lower[j] = b.lower;
    upper[j] = b.upper;
  }
}

}  // namespace legmotion
