#include "legmotion/model/robot_config.hpp"

#include <cmath>
#include <set>

namespace legmotion {

void RobotConfig::validate() const {
  if (urdf_path.empty()) throw InvalidArgument("urdf", "is empty");
  if (root_link.empty()) throw InvalidArgument("root_link", "is empty");
  const char* side_names[2] = {"left", "right"};
  std::set<std::string> seen;
  for (int s = 0; s < 2; ++s) {
    const std::string f = std::string("legs.") + side_names[s];
    if (leg_joints[s].size() != 6)
      throw InvalidArgument(f + ".joints", "needs 6 joints (hip yaw, roll, pitch, knee, ankle pitch, roll), got " +
                                               std::to_string(leg_joints[s].size()));
    for (const auto& j : leg_joints[s]) {
      if (j.empty()) throw InvalidArgument(f + ".joints", "has an empty joint name");
      if (!seen.insert(j).second) throw InvalidArgument(f + ".joints", "joint '" + j + "' is listed twice");
    }
    if (sole_frames[s].empty()) throw InvalidArgument(f + ".sole_frame", "is empty");
  }
  if (sole_polygon.size() < 3) throw InvalidArgument("sole_polygon", "needs at least 3 vertices");
  double area2 = 0.0;
  for (std::size_t i = 0; i < sole_polygon.size(); ++i) {
    const auto& a = sole_polygon[i];
    const auto& b = sole_polygon[(i + 1) % sole_polygon.size()];
    if (!a.allFinite()) throw InvalidArgument("sole_polygon[" + std::to_string(i) + "]", "must be finite");
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  if (area2 <= 0.0) throw InvalidArgument("sole_polygon", "must be counter-clockwise with a positive area");
  std::set<std::string> spheres;
  for (std::size_t i = 0; i < collision_spheres.size(); ++i) {
    const auto& c = collision_spheres[i];
    const std::string f = "collision_spheres[" + std::to_string(i) + "]";
    if (c.name.empty()) throw InvalidArgument(f + ".name", "is empty");
    if (!spheres.insert(c.name).second) throw InvalidArgument(f + ".name", "'" + c.name + "' is used twice");
    if (c.link.empty()) throw InvalidArgument(f + ".link", "is empty");
    if (!c.center.allFinite()) throw InvalidArgument(f + ".center", "must be finite");
    if (!std::isfinite(c.radius) || c.radius <= 0.0) throw InvalidArgument(f + ".radius", "must be positive");
  }
  for (std::size_t i = 0; i < collision_pairs.size(); ++i) {
    const std::string f = "collision_pairs[" + std::to_string(i) + "]";
    if (!spheres.count(collision_pairs[i].first))
      throw InvalidArgument(f, "unknown sphere '" + collision_pairs[i].first + "'");
    if (!spheres.count(collision_pairs[i].second))
      throw InvalidArgument(f, "unknown sphere '" + collision_pairs[i].second + "'");
    if (collision_pairs[i].first == collision_pairs[i].second)
      throw InvalidArgument(f, "pairs a sphere with itself");
  }
  if (half_sitting.size() != 12) throw InvalidArgument("half_sitting_deg", "needs a value for each of the 12 leg joints");
  if (!half_sitting.allFinite()) throw InvalidArgument("half_sitting_deg", "must be finite");
  for (const auto& kv : locked_joints) {
    if (!std::isfinite(kv.second)) throw InvalidArgument("locked_joints." + kv.first, "must be finite");
  }
}

std::vector<std::string> RobotConfig::joint_names() const {
  std::vector<std::string> names(leg_joints[index(Side::Right)]);
  names.insert(names.end(), leg_joints[index(Side::Left)].begin(), leg_joints[index(Side::Left)].end());
  return names;
}

}  // namespace legmotion
