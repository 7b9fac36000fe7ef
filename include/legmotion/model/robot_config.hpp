// What the project needs to know about a biped beyond its URDF: which joints form the legs,
// where the soles are, and the collision geometry of Section III-A.
// Parsed from YAML by the Python layer (python/legmotion/robot_config.py).
#pragma once

#include <Eigen/Core>
#include <limits>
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

/// A sole frame the URDF does not have: added to link `parent_link` at `xyz`, `rpy` (the URDF
/// <origin> convention: R = Rz(yaw) Ry(pitch) Rx(roll)). An empty parent_link means the sole frame
/// is already a frame of the URDF.
struct SoleOffset {
  std::string parent_link;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  ///< [m] in the parent link frame
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  ///< [rad]
};

/// Overrides of a leg joint's URDF <limit>; NaN keeps the URDF's value.
struct JointLimitOverride {
  double lower = std::numeric_limits<double>::quiet_NaN();     ///< [rad]
  double upper = std::numeric_limits<double>::quiet_NaN();     ///< [rad]
  double velocity = std::numeric_limits<double>::quiet_NaN();  ///< [rad/s]
};

/// Where the ZMP reference (and the stance centre) sits on each foot.
enum class ZmpPoint {
  SoleCentre,  ///< the centroid of the foot's sole polygon (default)
  SoleFrame,   ///< the sole frame's origin
  Custom,      ///< RobotConfig::zmp_points, in each sole frame
};

struct RobotConfig {
  std::string name;
  std::string urdf_path;
  std::string root_link;  ///< the waist link, root of the URDF tree
  /// Leg joints by role: hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll, whatever
  /// their order along the URDF chain (joints are looked up by name). [0] left and [1] right.
  /// The joint vector q is right leg then left leg (HRP-2's order), each in this role order.
  std::vector<std::string> leg_joints[2];
  /// Joints of the URDF that are not leg joints, held at these values (others at zero).
  std::map<std::string, double> locked_joints;
  std::string sole_frames[2];  ///< [0] left, [1] right
  /// Sole frames added by the config (empty parent_link: the frame is in the URDF).
  SoleOffset sole_offsets[2];
  /// Sole outline in its sole frame, counter-clockwise, convex [m], for both feet unless
  /// sole_polygons[s] is given.
  std::vector<Eigen::Vector2d> sole_polygon;
  /// Per-foot sole outlines, each in its own sole frame; an empty one falls back to sole_polygon.
  std::vector<Eigen::Vector2d> sole_polygons[2];
  /// Joint limit overrides by leg joint name (applied over the URDF's limits).
  std::map<std::string, JointLimitOverride> joint_limits;
  /// ZMP reference point of each foot (Section II's planned ZMP, and the stance centre).
  ZmpPoint zmp_point = ZmpPoint::SoleCentre;
  Eigen::Vector2d zmp_points[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};  ///< Custom only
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

  /// The sole outline of foot s in its sole frame: every user of a sole polygon asks here.
  const std::vector<Eigen::Vector2d>& sole_polygon_of(Side s) const;
  /// The ZMP reference point of foot s in its sole frame (zmp_point).
  Eigen::Vector2d zmp_point_of(Side s) const;
  /// Field path of a sole polygon in the config ("sole_polygon" or "sole_polygon.left").
  std::string sole_polygon_field(Side s) const;
};

}  // namespace legmotion
