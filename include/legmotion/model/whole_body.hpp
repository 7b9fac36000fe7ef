// The whole robot as a free-flyer multi-body model, for the in-process verdict
// (verdict/walk_checks.hpp): the URDF with a free-floating root (the waist link), the 12 leg
// joints moving and every other joint locked at `locked_joints` (or zero), exactly as
// shared/tools/check_run.py builds it. It gives the world poses of the sole frames and of the
// collision-sphere centres, the centre of mass and the centroidal momentum, for a world waist pose
// and the 12 leg joints.
//
// Pinocchio stays inside src/model/whole_body.cpp (the second and last translation unit that
// includes it, beside src/model/robot_model.cpp); this header is plain Eigen.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>

#include "legmotion/model/leg_kinematics.hpp"
#include "legmotion/model/robot_config.hpp"

namespace legmotion {

/// Velocity of the whole body: the root (waist) twist [v; w] in the root frame (Pinocchio's
/// free-flyer convention), then the 12 leg joint rates in q order (right leg, left leg).
using Vector18 = Eigen::Matrix<double, 6 + kLegDofs, 1>;

/// Centroidal momentum h_G = [m c'; L]: the linear momentum and the angular momentum about the
/// centre of mass, world axes.
struct CentroidalMomentum {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< centre of mass c, world [m]
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   ///< m c' [kg m/s]
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();  ///< L about c [kg m^2/s]
};

/// World poses of the sole frames and world positions of the collision-sphere centres.
struct WholeBodyFrames {
  Eigen::Isometry3d sole[2] = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};  ///< [0] left
  Eigen::Matrix3Xd sphere_centers;  ///< one column per sphere of the robot config [m]
  void resize(int n_spheres) { sphere_centers.setZero(3, n_spheres); }
};

/// Queries reuse one preallocated Pinocchio data: a WholeBodyModel serves one thread at a time.
/// Every query is allocation-free.
class WholeBodyModel {
 public:
  /// Loads the URDF with a free-flyer root; throws InvalidArgument naming the field.
  explicit WholeBodyModel(const RobotConfig& config);
  ~WholeBodyModel();
  WholeBodyModel(WholeBodyModel&&) noexcept;
  WholeBodyModel& operator=(WholeBodyModel&&) noexcept;
  WholeBodyModel(const WholeBodyModel&) = delete;
  WholeBodyModel& operator=(const WholeBodyModel&) = delete;

  /// Sum of the masses of every body (locked ones included) [kg].
  double total_mass() const { return mass_; }
  int n_spheres() const { return n_spheres_; }
  /// Leg joint limits from the URDF, q order [rad], [rad/s].
  const Vector12& lower_limits() const { return q_min_; }
  const Vector12& upper_limits() const { return q_max_; }
  const Vector12& velocity_limits() const { return v_max_; }

  /// Sole poses and sphere centres in the world (out resized by out.resize(n_spheres())).
  void frames(const Eigen::Isometry3d& waist, const Vector12& q, WholeBodyFrames& out) const;

  /// The constant velocity that moves configuration a to configuration b in time dt, on the
  /// configuration manifold: pinocchio::difference(q_a, q_b) / dt (the root part is
  /// log6(M_a^-1 M_b) / dt, in the frame of M_a).
  Vector18 velocity_between(const Eigen::Isometry3d& waist_a, const Vector12& q_a,
                            const Eigen::Isometry3d& waist_b, const Vector12& q_b, double dt) const;

  /// Centre of mass and centroidal momentum at (waist, q) moving with v
  /// (pinocchio::computeCentroidalMomentum).
  CentroidalMomentum centroidal_momentum(const Eigen::Isometry3d& waist, const Vector12& q,
                                         const Vector18& v) const;

  /// Centre of mass at (waist, q), world [m].
  Eigen::Vector3d com(const Eigen::Isometry3d& waist, const Vector12& q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double mass_ = 0.0;
  int n_spheres_ = 0;
  Vector12 q_min_, q_max_, v_max_;
};

}  // namespace legmotion
