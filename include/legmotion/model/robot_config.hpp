// What the project needs to know about a biped beyond its URDF: which joints form the legs,
// where the soles are, and the collision geometry of Section III-A.
// Parsed from YAML by the Python layer (python/legmotion/robot_config.py).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "legmotion/common.hpp"

namespace legmotion {

/// A collision sphere rigidly attached to a link (Section III-D: three per shank, two per foot).
struct CollisionSphere {
  std::string name;
  std::string link;                              ///< URDF link the sphere moves with
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< [m] in the link frame
  double radius = 0.0;                           ///< [m]
};

struct RobotConfig {
  std::string name;
  std::string urdf_path;
  std::string root_link;  ///< the waist link, root of the URDF tree
  /// Leg joints in chain order (hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll),
  /// [0] left and [1] right. The joint vector q is right leg then left leg (HRP-2's order).
  std::vector<std::string> leg_joints[2];
  /// Joints of the URDF that are not leg joints, held at these values (others at zero).
  std::map<std::string, double> locked_joints;
  std::string sole_frames[2];  ///< [0] left, [1] right
  /// Sole outline in its sole frame, counter-clockwise [m].
  std::vector<Eigen::Vector2d> sole_polygon;
  std::vector<CollisionSphere> collision_spheres;
  /// Pairs of sphere names checked by the velocity dampers of Eq. (2)-(3).
  std::vector<std::pair<std::string, std::string>> collision_pairs;
  /// Initial posture (12 leg joints in q order) [rad].
  Eigen::VectorXd half_sitting;

  /// Throws InvalidArgument naming the bad field. File-level checks (the URDF exists, joints and
  /// links are in it) happen when a RobotModel is built.
  void validate() const;

  /// Names of the 12 joints in q order (right leg, then left leg).
  std::vector<std::string> joint_names() const;
};

}  // namespace legmotion
