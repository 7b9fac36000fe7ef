// Landing position modification (Section V).
//
// A (Section V-A): the swing sole at landing pose L overlaps the support sole iff the landing
// origin lies in the forbidden region F = (support sole grown by the margin) (+) (-R(L.yaw) S).
// If it does, the minimum translation removing the overlap is the vector from the origin to the
// closest point of F's boundary; the landing is moved by it (plus kOverlapEpsilon outward, so
// the origin ends strictly outside F). The yaw is kept.
// B (Section V-B, Eq. (10)-(11)): p_xy := p_xy - R_z(support_yaw) [e_x, e_y] dt, with e the
// relaxation of the swing-foot position constraint, expressed in the support sole frame.
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "legmotion/common.hpp"
#include "legmotion/footstep_plan.hpp"
#include "legmotion/geometry/convex_polygon.hpp"

namespace legmotion {

/// Extra push [m] beyond the boundary of the forbidden region.
constexpr double kOverlapEpsilon = 1e-6;

struct OverlapResult {
  bool modified = false;                                   ///< an overlap was removed
  Eigen::Vector2d translation = Eigen::Vector2d::Zero();  ///< applied to the landing [m], world
  Pose2 landing;                                           ///< the (possibly moved) landing pose
};

/// Section V-A. `support_sole` and `landing` are world poses of the sole frames; `sole_polygon`
/// is in the sole frame (both feet share it); `foot_margin` >= 0 is the gap to keep.
/// Allocation-free.
OverlapResult resolve_overlap(const Pose2& support_sole, const Pose2& landing,
                              const ConvexPolygon& sole_polygon, double foot_margin);

/// Eq. (10)-(11): landing - R_z(support_yaw) [e_x, e_y] dt (yaw kept).
/// Section V-A for a swing foot of side `swing_side`: the minimum translation among those that
/// do not push the landing across the support leg (through an edge of the region whose outward
/// normal points to the far side, cosine below -kCrossingCosine with the swing foot's own side).
/// An ill-placed left footstep on top of the right sole is moved left, not to the right of the
/// right sole where the legs would cross deeply. The pattern generator uses this version.
constexpr double kCrossingCosine = 0.5;
OverlapResult resolve_overlap(const Pose2& support_sole, const Pose2& landing,
                              const ConvexPolygon& sole_polygon, double foot_margin, Side swing_side);

/// The same two, each foot with its own outline: `support_polygon` in the support sole frame,
/// `swing_polygon` in the swing (landing) sole frame (RobotConfig::sole_polygon_of).
OverlapResult resolve_overlap(const Pose2& support_sole, const Pose2& landing, const ConvexPolygon& support_polygon,
                              const ConvexPolygon& swing_polygon, double foot_margin);
OverlapResult resolve_overlap(const Pose2& support_sole, const Pose2& landing, const ConvexPolygon& support_polygon,
                              const ConvexPolygon& swing_polygon, double foot_margin, Side swing_side);

Pose2 apply_relaxation_feedback(const Pose2& landing, double support_yaw,
                                const Eigen::Vector2d& e_xy, double dt);

/// Section V-A on given footsteps: in order, each landing is checked against the support foot
/// at that step (the other foot once the previous steps have landed, modifications included)
/// and moved if needed. Returns the number of modified footsteps.
std::size_t resolve_plan_overlaps(FootstepPlan& plan, const ConvexPolygon& sole_polygon,
                                  double foot_margin);
/// The same with per-foot outlines ([0] left, [1] right sole frame).
std::size_t resolve_plan_overlaps(FootstepPlan& plan, const ConvexPolygon& left_sole, const ConvexPolygon& right_sole,
                                  double foot_margin);

}  // namespace legmotion
