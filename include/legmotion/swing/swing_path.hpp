// Shortest swing paths around the foot-foot forbidden region (Section IV, Fig. 8).
//
// The swing sole origin must not pass through the forbidden region F (convex: the Minkowski sum
// of the support sole and the inverted swing sole). The two locally shortest paths from a start
// s to a goal g around F are the two chains between s and g of the boundary of conv(F u {s, g});
// when the straight segment does not cross F's interior it is one of them. The path used is the
// one that does not cross the outside half-line (from the support sole origin, along its lateral
// axis away from the other leg); if both or neither do, the shorter one.
#pragma once

#include <array>

#include <Eigen/Core>

#include "legmotion/geometry/convex_polygon.hpp"

namespace legmotion {

/// A polyline with fixed capacity (region vertices + start, goal and their projections).
class SwingPath {
 public:
  static constexpr int kMaxVertices = ConvexPolygon::kMaxVertices + 4;

  int size() const { return count_; }
  bool empty() const { return count_ == 0; }
  const Eigen::Vector2d& vertex(int i) const { return vertices_[static_cast<std::size_t>(i)]; }
  const Eigen::Vector2d& front() const { return vertices_[0]; }
  const Eigen::Vector2d& back() const { return vertices_[static_cast<std::size_t>(count_ - 1)]; }

  void clear() { count_ = 0; }
  /// Appends p unless it repeats the last vertex (within 1e-12 m); ignored when full.
  void push_back(const Eigen::Vector2d& p);

  double length() const;
  /// Divide(path, ratio) of Algorithm 1: the point at arc length ratio * length() from the
  /// front (ratio clamped to [0, 1]; ratio >= 1 gives back() exactly).
  Eigen::Vector2d divide(double ratio) const;
  /// True when a segment of the path meets the half-line {origin + t direction, t >= 0}
  /// (touching counts).
  bool crosses_half_line(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction) const;

 private:
  std::array<Eigen::Vector2d, kMaxVertices> vertices_;
  int count_ = 0;
};

/// Divide(path, ratio) of Algorithm 1 (same as path.divide(ratio)).
inline Eigen::Vector2d divide(const SwingPath& path, double ratio) { return path.divide(ratio); }

/// The two shortest paths from `start` to `goal` around the convex `region` (its interior is
/// forbidden): `ccw` goes around the region counter-clockwise (region on its left), `cw`
/// clockwise. A start or goal strictly inside the region (by more than 1e-9 m) is joined to its
/// closest boundary point by a first/last segment. When start and goal coincide, or the straight
/// segment is a shortest path in both senses (one point shadows the other), both are the straight
/// segment. Allocation-free.
void shortest_paths(const ConvexPolygon& region, const Eigen::Vector2d& start,
                    const Eigen::Vector2d& goal, SwingPath& ccw, SwingPath& cw);

/// Index (0 for `a`, 1 for `b`) of the path to follow: the one that does not cross the outside
/// half-line; if both or neither do, the shorter (ties: `a`).
int choose_path(const SwingPath& a, const SwingPath& b, const Eigen::Vector2d& half_line_origin,
                const Eigen::Vector2d& half_line_direction);

/// The outside half-line of Section IV: starts at the support sole origin, along the support
/// sole's lateral axis away from the other leg (+y of a left support sole, -y of a right one).
Eigen::Vector2d outside_direction(Side support_side, const Pose2& support_sole);

/// Forbidden region of the swing sole origin: support sole (world, grown by `margin`) (+)
/// inverted swing sole rotated to `swing_yaw`. `sole_polygon` is in the sole frame.
ConvexPolygon forbidden_region(const Pose2& support_sole, double swing_yaw,
                               const ConvexPolygon& sole_polygon, double margin);
/// The same with each foot's own outline: `support_polygon` in the support sole frame,
/// `swing_polygon` in the swing sole frame.
ConvexPolygon forbidden_region(const Pose2& support_sole, double swing_yaw, const ConvexPolygon& support_polygon,
                               const ConvexPolygon& swing_polygon, double margin);

}  // namespace legmotion
