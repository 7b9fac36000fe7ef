#include "legmotion/model/robot_config.hpp"

#include <cmath>
#include <set>

#include "legmotion/input_bounds.hpp"

namespace legmotion {

namespace {
// Every entry finite and at most `bound` in magnitude (input_bounds.hpp).
template <typename V>
bool within(const V& v, double bound) {
  return v.allFinite() && (v.size() == 0 || v.cwiseAbs().maxCoeff() <= bound);
}
// At least 3 finite vertices, counter-clockwise, convex (every turn to the left and one turn
// around in total: a star polygon turns twice).
void check_sole_polygon(const std::vector<Eigen::Vector2d>& poly, const std::string& f) {
  const std::size_t n = poly.size();
  if (n < 3) throw InvalidArgument(f, "needs at least 3 vertices");
  double area2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!poly[i].allFinite()) throw InvalidArgument(f + "[" + std::to_string(i) + "]", "must be finite");
    if (poly[i].cwiseAbs().maxCoeff() > bounds::kMaxSoleExtent)
      throw InvalidArgument(f + "[" + std::to_string(i) + "]", "must be within 1 m of the sole frame");
    area2 += poly[i].x() * poly[(i + 1) % n].y() - poly[i].y() * poly[(i + 1) % n].x();
  }
  if (!(area2 > 0.0)) throw InvalidArgument(f, "must be counter-clockwise with a positive area");
  if (area2 / 2.0 < bounds::kMinSoleArea) throw InvalidArgument(f, "has an area below 1 cm^2: it cannot carry a robot");
  double turning = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = poly[(i + 1) % n] - poly[i];
    const Eigen::Vector2d b = poly[(i + 2) % n] - poly[(i + 1) % n];
    if (a.norm() < 1e-9) throw InvalidArgument(f + "[" + std::to_string((i + 1) % n) + "]", "repeats the previous vertex");
    const double cr = a.x() * b.y() - a.y() * b.x();
    if (cr < -1e-12 * a.norm() * b.norm())
      throw InvalidArgument(f + "[" + std::to_string((i + 1) % n) + "]",
                            "makes the polygon non-convex (a right turn); the sole outline must be convex");
    turning += std::atan2(cr, a.dot(b));
  }
  if (std::abs(turning - 2.0 * M_PI) > 1e-6)
    throw InvalidArgument(f, "is not a simple convex polygon (it winds around more than once)");
}
}  // namespace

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
  // Sole outlines: convex, counter-clockwise, finite (each foot's, or the shared one).
  bool shared_used = false;
  for (int s = 0; s < 2; ++s) {
    if (sole_polygons[s].empty()) {
      shared_used = true;
    } else {
      check_sole_polygon(sole_polygons[s], sole_polygon_field(static_cast<Side>(s)));
    }
  }
  if (shared_used) check_sole_polygon(sole_polygon, "sole_polygon");
  for (int s = 0; s < 2; ++s) {
    const std::string f = std::string("legs.") + side_names[s] + ".sole_offset";
    const SoleOffset& o = sole_offsets[s];
    if (!within(o.xyz, bounds::kMaxLinkOffset)) throw InvalidArgument(f + ".xyz", "must be finite and within 2 m");
    if (!within(o.rpy, bounds::kMaxJointAngle)) throw InvalidArgument(f + ".rpy", "must be finite and within 2 pi rad");
    if (o.parent_link.empty() && (!o.xyz.isZero(0.0) || !o.rpy.isZero(0.0)))
      throw InvalidArgument(f + ".parent", "is empty but an offset is given");
  }
  if (zmp_point == ZmpPoint::Custom) {
    for (int s = 0; s < 2; ++s) {
      const std::string f = std::string("zmp_point.") + side_names[s];
      if (!within(zmp_points[s], bounds::kMaxSoleExtent)) throw InvalidArgument(f, "must be finite and within 1 m");
      const auto& poly = sole_polygon_of(static_cast<Side>(s));
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - poly[i];
        const Eigen::Vector2d r = zmp_points[s] - poly[i];
        if (e.x() * r.y() - e.y() * r.x() < 0.0)
          throw InvalidArgument(f, "is outside the foot's sole polygon");
      }
    }
  } else if (zmp_point != ZmpPoint::SoleCentre && zmp_point != ZmpPoint::SoleFrame) {
    throw InvalidArgument("zmp_point", "unknown value");
  }
  for (const auto& kv : joint_limits) {
    const std::string f = "joint_limits." + kv.first;
    const JointLimitOverride& l = kv.second;
    if (!seen.count(kv.first)) throw InvalidArgument(f, "is not a leg joint (only leg joint limits are used)");
    if (std::abs(l.lower) > bounds::kMaxJointAngle) throw InvalidArgument(f + ".lower", "must be finite and within 2 pi rad");
    if (std::abs(l.upper) > bounds::kMaxJointAngle) throw InvalidArgument(f + ".upper", "must be finite and within 2 pi rad");
    if (!std::isnan(l.lower) && !std::isnan(l.upper) && l.lower >= l.upper)
      throw InvalidArgument(f, "lower must be below upper");
    if (!std::isnan(l.velocity) && !(l.velocity > 0.0 && l.velocity <= bounds::kMaxJointSpeed))
      throw InvalidArgument(f + ".velocity", "must be positive and at most 100 rad/s");
    if (std::isnan(l.lower) && std::isnan(l.upper) && std::isnan(l.velocity))
      throw InvalidArgument(f, "overrides nothing (give lower, upper or velocity)");
  }
  if (collision_spheres.empty()) throw InvalidArgument("collision_spheres", "needs at least one sphere on each leg");
  if (collision_pairs.empty())
    throw InvalidArgument("collision_pairs", "is empty: without a pair the legs are never kept apart");
  std::set<std::string> spheres;
  for (std::size_t i = 0; i < collision_spheres.size(); ++i) {
    const auto& c = collision_spheres[i];
    const std::string f = "collision_spheres[" + std::to_string(i) + "]";
    if (c.name.empty()) throw InvalidArgument(f + ".name", "is empty");
    if (!spheres.insert(c.name).second) throw InvalidArgument(f + ".name", "'" + c.name + "' is used twice");
    if (c.link.empty()) throw InvalidArgument(f + ".link", "is empty");
    if (!within(c.center, bounds::kMaxLinkOffset)) throw InvalidArgument(f + ".center", "must be finite and within 2 m");
    if (!(c.radius > 0.0 && c.radius <= bounds::kMaxRadius))
      throw InvalidArgument(f + ".radius", "must be positive and at most 1 m");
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
  if (!within(half_sitting, bounds::kMaxJointAngle)) throw InvalidArgument("half_sitting_deg", "must be finite and within 360 deg");
  for (const auto& kv : locked_joints) {
    if (!(std::abs(kv.second) <= bounds::kMaxJointAngle))
      throw InvalidArgument("locked_joints." + kv.first, "must be finite and within 2 pi rad");
    if (seen.count(kv.first)) throw InvalidArgument("locked_joints." + kv.first, "is a leg joint: a leg joint cannot be locked");
  }
}

const std::vector<Eigen::Vector2d>& RobotConfig::sole_polygon_of(Side s) const {
  const auto& own = sole_polygons[index(s)];
  return own.empty() ? sole_polygon : own;
}

std::string RobotConfig::sole_polygon_field(Side s) const {
  if (sole_polygons[index(s)].empty()) return "sole_polygon";
  return s == Side::Left ? "sole_polygon.left" : "sole_polygon.right";
}

// Area centroid of a simple polygon: c = sum (p_i + p_j)(p_i x p_j) / (3 sum p_i x p_j).
Eigen::Vector2d RobotConfig::zmp_point_of(Side s) const {
  switch (zmp_point) {
    case ZmpPoint::SoleFrame:
      return Eigen::Vector2d::Zero();
    case ZmpPoint::Custom:
      return zmp_points[index(s)];
    case ZmpPoint::SoleCentre:
      break;
  }
  const auto& poly = sole_polygon_of(s);
  double a2 = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& p = poly[i];
    const auto& q = poly[(i + 1) % poly.size()];
    const double cr = p.x() * q.y() - p.y() * q.x();
    a2 += cr;
    c += (p + q) * cr;
  }
  if (!(std::abs(a2) > 0.0)) return Eigen::Vector2d::Zero();
  return c / (3.0 * a2);
}

std::vector<std::string> RobotConfig::joint_names() const {
  std::vector<std::string> names(leg_joints[index(Side::Right)]);
  names.insert(names.end(), leg_joints[index(Side::Left)].begin(), leg_joints[index(Side::Left)].end());
  return names;
}

}  // namespace legmotion
