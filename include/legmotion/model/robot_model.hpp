// The robot: URDF + RobotConfig, and the kinematics of Eq. (1) relative to the support sole.
// This is the only interface to Pinocchio, which stays inside src/model/robot_model.cpp.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "legmotion/model/leg_kinematics.hpp"
#include "legmotion/model/robot_config.hpp"

namespace legmotion {

/// Queries reuse one preallocated Pinocchio data: a RobotModel serves one thread at a time.
class RobotModel {
 public:
  /// Loads the URDF, adds the config's sole frames (sole_offsets) and applies its joint limit
  /// overrides, and checks the config against it; throws InvalidArgument naming the field.
  explicit RobotModel(const RobotConfig& config);
  ~RobotModel();
  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;
  RobotModel(const RobotModel&) = delete;
  RobotModel& operator=(const RobotModel&) = delete;

  const RobotConfig& config() const { return config_; }
  int n_spheres() const { return static_cast<int>(config_.collision_spheres.size()); }
  /// Sphere index pairs of the collision pairs, in config order.
  const std::vector<std::pair<int, int>>& collision_pairs() const { return pairs_; }
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  /// The leg sphere i moves with: index(Side) of its leg, or -1 for neither (the body).
  int sphere_leg(int i) const { return sphere_legs_[static_cast<std::size_t>(i)]; }

  const Vector12& lower_limits() const { return q_min_; }
  const Vector12& upper_limits() const { return q_max_; }
  const Vector12& velocity_limits() const { return v_max_; }
  double total_mass() const { return mass_; }

  /// Fills `out` (allocation-free once out.resize(n_spheres()) was called).
  void compute(const Vector12& q, Side support, LegKinematics& out) const;

  /// Pose of the sole of side s in the waist frame.
  Eigen::Isometry3d sole_in_waist(const Vector12& q, Side s) const;
  /// Centre of mass in the waist frame.
  Eigen::Vector3d com_in_waist(const Vector12& q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RobotConfig config_;
  std::vector<std::pair<int, int>> pairs_;
  std::vector<int> sphere_legs_;
  std::vector<std::string> joint_names_;
  Vector12 q_min_, q_max_, v_max_;
  double mass_ = 0.0;
};

}  // namespace legmotion
