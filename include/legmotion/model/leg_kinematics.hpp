// Kinematic quantities of one cycle, all relative to the support sole (Eq. 1).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "legmotion/common.hpp"

namespace legmotion {

constexpr int kLegDofs = 12;

using Matrix6x12 = Eigen::Matrix<double, 6, kLegDofs>;
using Matrix3x12 = Eigen::Matrix<double, 3, kLegDofs>;
using Vector12 = Eigen::Matrix<double, kLegDofs, 1>;

/// Poses and Jacobians expressed in the support-sole frame S. Jacobian rows are
/// [linear; angular]: J * qdot = [v; w], the velocity of the frame origin and the angular
/// velocity, both relative to S and expressed in S. Columns follow q (right leg, left leg).
struct LegKinematics {
  Side support = Side::Left;
  Eigen::Isometry3d waist_in_support = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d swing_sole_in_support = Eigen::Isometry3d::Identity();
  /// The support sole in the waist frame (the inverse of waist_in_support).
  Eigen::Isometry3d support_sole_in_waist = Eigen::Isometry3d::Identity();
  Matrix6x12 waist_jacobian = Matrix6x12::Zero();
  Matrix6x12 swing_sole_jacobian = Matrix6x12::Zero();
  /// Sphere centres in S, one column per sphere of the robot config.
  Eigen::Matrix3Xd sphere_centers;
  /// Rows 3k..3k+2: Jacobian of sphere k's centre, in S.
  Eigen::Matrix<double, Eigen::Dynamic, kLegDofs> sphere_jacobians;
  /// Centre of mass of the whole robot in S [m].
  Eigen::Vector3d com = Eigen::Vector3d::Zero();

  void resize(int n_spheres) {
    sphere_centers.setZero(3, n_spheres);
    sphere_jacobians.setZero(3 * n_spheres, kLegDofs);
  }
};

}  // namespace legmotion
