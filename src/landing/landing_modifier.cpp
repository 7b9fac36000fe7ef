#include "legmotion/landing/landing_modifier.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "legmotion/swing/swing_path.hpp"

namespace legmotion {

OverlapResult resolve_overlap(const Pose2& support_sole, const Pose2& landing,
                              const ConvexPolygon& sole_polygon, double foot_margin) {
  return resolve_overlap(support_sole, landing, sole_polygon, sole_polygon, foot_margin);
}

OverlapResult resolve_overlap(const Pose2& support_sole, const Pose2& landing,
                              const ConvexPolygon& sole_polygon, double foot_margin, Side swing_side) {
  return resolve_overlap(support_sole, landing, sole_polygon, sole_polygon, foot_margin, swing_side);
}

OverlapResult resolve_overlap(const Pose2& support_sole, const Pose2& landing, const ConvexPolygon& support_polygon,
                              const ConvexPolygon& swing_polygon, double foot_margin) {
  OverlapResult result;
  result.landing = landing;
  const ConvexPolygon region = forbidden_region(support_sole, landing.yaw, support_polygon, swing_polygon, foot_margin);
  const Eigen::Vector2d origin(landing.x, landing.y);
  if (!region.contains(origin)) return result;

  const Eigen::Vector2d closest = region.closest_boundary_point(origin);
  const Eigen::Vector2d to_boundary = closest - origin;
  const double depth = to_boundary.norm();
  // On the boundary the direction is the outward normal of the edge the origin lies on.
  const Eigen::Vector2d outward = depth > 1e-12 ? Eigen::Vector2d(to_boundary / depth)
                                                : region.edge_normal(region.closest_edge(origin));
  result.modified = true;
  result.translation = to_boundary + kOverlapEpsilon * outward;
  result.landing.x += result.translation.x();
  result.landing.y += result.translation.y();
  return result;
}

OverlapResult resolve_overlap(const Pose2& support_sole, const Pose2& landing, const ConvexPolygon& support_polygon,
                              const ConvexPolygon& swing_polygon, double foot_margin, Side swing_side) {
  OverlapResult result;
  result.landing = landing;
  const ConvexPolygon region = forbidden_region(support_sole, landing.yaw, support_polygon, swing_polygon, foot_margin);
  const Eigen::Vector2d origin(landing.x, landing.y);
  if (!region.contains(origin)) return result;
  // The swing foot's own side of the support sole: +y of the support for a left swing foot.
  const Eigen::Vector2d own = (swing_side == Side::Left ? 1.0 : -1.0) *
                              Eigen::Vector2d(-std::sin(support_sole.yaw), std::cos(support_sole.yaw));
  // Leaving a convex region through edge i's supporting line takes the translation
  // depth_i n_i; the minimum over all edges is the minimum translation of the unsided version.
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d best_normal = Eigen::Vector2d::Zero();
  for (int i = 0; i < region.size(); ++i) {
    const Eigen::Vector2d n = region.edge_normal(i);
    if (n.dot(own) < -kCrossingCosine) continue;  // would push the foot across the support leg
    const double depth = n.dot(region.vertex(i) - origin);
    if (depth < best) {
      best = depth;
      best_normal = n;
    }
  }
  if (!std::isfinite(best)) return resolve_overlap(support_sole, landing, support_polygon, swing_polygon, foot_margin);
  result.modified = true;
  result.translation = (std::max(best, 0.0) + kOverlapEpsilon) * best_normal;
  result.landing.x += result.translation.x();
  result.landing.y += result.translation.y();
  return result;
}

Pose2 apply_relaxation_feedback(const Pose2& landing, double support_yaw,
                                const Eigen::Vector2d& e_xy, double dt) {
  const double c = std::cos(support_yaw), s = std::sin(support_yaw);
  Pose2 out = landing;
  out.x -= (c * e_xy.x() - s * e_xy.y()) * dt;
  out.y -= (s * e_xy.x() + c * e_xy.y()) * dt;
  return out;
}

std::size_t resolve_plan_overlaps(FootstepPlan& plan, const ConvexPolygon& sole_polygon,
                                  double foot_margin) {
  return resolve_plan_overlaps(plan, sole_polygon, sole_polygon, foot_margin);
}

std::size_t resolve_plan_overlaps(FootstepPlan& plan, const ConvexPolygon& left_sole, const ConvexPolygon& right_sole,
                                  double foot_margin) {
  const ConvexPolygon* soles[2] = {&left_sole, &right_sole};
  std::size_t modified = 0;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const Footstep& step = plan[i];
    const Pose2 support = plan.foot_before_step(i, other(step.side));
    const OverlapResult r =
        resolve_overlap(support, step.pose, *soles[index(other(step.side))], *soles[index(step.side)], foot_margin);
    if (r.modified) {
      plan.set_landing(i, r.landing);
      ++modified;
    }
  }
  return modified;
}

}  // namespace legmotion
