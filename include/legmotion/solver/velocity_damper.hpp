// Velocity dampers (Faverjon and Tournassoud), Section III-A and III-B: inequality rows on the
// joint velocities that let two bodies, or a joint and its limit, approach each other no faster
// than a rate proportional to the remaining margin.
//
// Sphere pair, Eq. (2)-(3), with d = |c_1 - c_2| - r_1 - r_2 and n = (c_1 - c_2) / |c_1 - c_2|:
//   n^T (J_1 - J_2) qdot >= -xi (d - d_s) / (d_i - d_s)      if d < d_i
// (for spheres the closest points move like the centres along n, so the centre Jacobians serve).
//
// Joint j, Eq. (4)-(6), written with the margins to the limits m+ = q+ - q, m- = q - q-:
//   qdot_max(q) = min( qdot+,  xi_v (m+ - q_s) / (q_i - q_s) )
//   qdot_min(q) = max(-qdot+, -xi_v (m- - q_s) / (q_i - q_s) )
// Taken literally, Eq. (5)-(6) switch from the damper to the velocity limit at m = q_i, which is a
// jump unless xi_v equals that joint's velocity limit. The min/max above is continuous in q for
// every xi_v, equals Eq. (5)-(6) wherever the damper is below the velocity limit, and never
// exceeds the velocity limit (the literal damper does for xi_v > qdot+ just inside q_i).
//
// Discrete integration q' = q + dt qdot keeps m' - q_s >= (1 - dt xi_v / (q_i - q_s)) (m - q_s),
// so with dt xi_v <= q_i - q_s (checked by LegQpSettings::validate) a joint that starts at least q_s
// inside its range never comes closer than q_s to the limit. docs/solver.md has the derivation
// and the corresponding (second-order) bound for the sphere pairs.
#pragma once

#include <Eigen/Core>

#include "legmotion/model/leg_kinematics.hpp"

namespace legmotion {

/// Right-hand side given to a row that must never become active (a pair farther than d_i, a
/// disabled constraint): C x >= -kInactiveBound. The QP keeps its size; the active-set solver
/// never selects such a row because its slack stays around 1e30.
constexpr double kInactiveBound = 1e30;

/// d_s, d_i and xi of Eq. (2) (defaults: the paper's values, Section III-D).
struct SphereDamperParameters {
  double safety_distance = 0.03;       ///< d_s [m]
  double interaction_distance = 0.2;   ///< d_i [m]
  double damping = 1.5;                ///< xi [m/s]
  void validate() const;
};

/// One row of Eq. (3): row * qdot >= bound.
struct SpherePairDamper {
  Eigen::Matrix<double, 1, kLegDofs> row = Eigen::Matrix<double, 1, kLegDofs>::Zero();  ///< n^T (J_1 - J_2)
  double bound = -kInactiveBound;   ///< -xi (d - d_s) / (d_i - d_s), or -kInactiveBound if d >= d_i
  double distance = 0.0;            ///< d [m]; negative when the spheres overlap
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  ///< n, from sphere 2 towards sphere 1
  bool active = false;              ///< d < d_i
  bool used_fallback_normal = false;  ///< the centres (nearly) coincide: n = fallback_normal
};

/// Eq. (2)-(3) for one pair of spheres (centres and their 3x12 Jacobians in one frame).
/// When |c_1 - c_2| < 1e-9 m the normal is undefined; `fallback_normal` (unit, e.g. the pair's
/// normal of the previous cycle) is used instead, so the row stays finite.
SpherePairDamper sphere_pair_damper(const Eigen::Vector3d& center_1, double radius_1,
                                    const Eigen::Ref<const Matrix3x12, 0, Eigen::OuterStride<>>& jacobian_1,
                                    const Eigen::Vector3d& center_2, double radius_2,
                                    const Eigen::Ref<const Matrix3x12, 0, Eigen::OuterStride<>>& jacobian_2,
                                    const SphereDamperParameters& parameters,
                                    const Eigen::Vector3d& fallback_normal);

/// xi_v, q_i and q_s of Eq. (5)-(6).
struct JointDamperParameters {
  double damping = 2.0;     ///< xi_v [rad/s]
  double influence = 0.2;   ///< q_i [rad]
  double safety = 0.02;     ///< q_s [rad]
  void validate() const;
};

struct JointVelocityBounds {
  double lower = 0.0;  ///< qdot_min(q) [rad/s]
  double upper = 0.0;  ///< qdot_max(q) [rad/s]
};

/// Eq. (4)-(6) for one joint, continuous form (see the header comment). `velocity_limit` is the
/// symmetric limit qdot+ = -qdot- > 0. The bounds contradict (lower > upper) only when the joint
/// is so far past a limit that the return the damper demands exceeds the velocity limit, or when
/// the range is narrower than 2 q_s.
JointVelocityBounds joint_velocity_bounds(double q, double lower_limit, double upper_limit,
                                          double velocity_limit, const JointDamperParameters& parameters);

/// Eq. (4)-(6) for the 12 leg joints.
void joint_velocity_bounds(const Vector12& q, const Vector12& lower_limits, const Vector12& upper_limits,
                           const Vector12& velocity_limits, const JointDamperParameters& parameters,
                           Vector12& lower, Vector12& upper);

}  // namespace legmotion
