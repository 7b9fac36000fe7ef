// Convex polygons on the ground plane, fixed capacity (no allocation in the per-cycle path).
//
// Used for the foot-foot forbidden region of Section IV / V-A: the swing sole, with origin o and
// yaw th, intersects the support sole P iff o is in  P (+) (-R(th) S)  (Minkowski sum of the
// support sole and the inverted swing sole).
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "legmotion/common.hpp"

namespace legmotion {

/// A convex polygon with counter-clockwise vertices, no duplicate and no collinear consecutive
/// vertices, and at least 3 vertices (non-zero area) once built by from_points().
class ConvexPolygon {
 public:
  static constexpr int kMaxVertices = 32;

  ConvexPolygon() = default;

  /// Convex hull of the points (duplicates and collinear points removed). Throws
  /// InvalidArgument("points", ...) when the hull is degenerate (all points collinear) or has
  /// more than kMaxVertices vertices, or a point is not finite.
  static ConvexPolygon from_points(const Eigen::Vector2d* points, int count);
  static ConvexPolygon from_points(const std::vector<Eigen::Vector2d>& points);
  /// Axis-aligned rectangle [x_min, x_max] x [y_min, y_max].
  static ConvexPolygon rectangle(double x_min, double x_max, double y_min, double y_max);

  int size() const { return count_; }
  bool empty() const { return count_ == 0; }
  const Eigen::Vector2d& vertex(int i) const { return vertices_[static_cast<std::size_t>(i)]; }
  /// Vertex i with the index taken modulo size() (negative allowed).
  const Eigen::Vector2d& vertex_cyclic(int i) const;
  /// Unit outward normal of edge i (from vertex i to vertex i+1).
  Eigen::Vector2d edge_normal(int i) const;

  /// Vertices mapped by the pose: p_world = R(yaw) p + [x, y].
  ConvexPolygon transformed(const Pose2& pose) const;
  /// Point reflection through the origin {-p} (a rotation by pi, so still CCW).
  ConvexPolygon inverted() const;
  /// Every edge offset outward by `margin` >= 0, adjacent offset edges intersected (the corners
  /// stay sharp, so the result contains every point within `margin` of the polygon).
  /// Throws InvalidArgument("margin", ...) when margin < 0 or not finite.
  ConvexPolygon grown(double margin) const;

  /// Closed polygon: true on the boundary.
  bool contains(const Eigen::Vector2d& p) const;
  /// True when p is strictly inside by more than `tolerance`.
  bool contains_strictly(const Eigen::Vector2d& p, double tolerance = 0.0) const;
  /// Closest point of the boundary (for p inside or outside).
  Eigen::Vector2d closest_boundary_point(const Eigen::Vector2d& p) const;
  /// Index of the edge holding closest_boundary_point(p).
  int closest_edge(const Eigen::Vector2d& p) const;
  /// Euclidean distance to the boundary, negative inside.
  double signed_distance(const Eigen::Vector2d& p) const;
  /// True when the open segment (a, b) passes through the open interior of the polygon by more
  /// than `tolerance` (a segment sliding along an edge or touching a corner does not).
  bool segment_crosses_interior(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                double tolerance = 1e-9) const;

  double area() const;
  double perimeter() const;

 private:
  std::array<Eigen::Vector2d, kMaxVertices> vertices_;
  int count_ = 0;

  friend ConvexPolygon minkowski_sum(const ConvexPolygon& a, const ConvexPolygon& b);
};

/// {p + q | p in a, q in b}, by merging the edge sequences sorted by angle: O(n + m), no
/// allocation. Throws InvalidArgument("b", ...) if the result exceeds kMaxVertices or an input
/// is empty.
ConvexPolygon minkowski_sum(const ConvexPolygon& a, const ConvexPolygon& b);

/// Convex hull of points[0..count) written CCW to hull_out (capacity count + 1); duplicates and
/// collinear points removed; `points` is sorted in place. Returns the vertex count (1 or 2 for
/// degenerate input). Allocation-free.
int convex_hull(Eigen::Vector2d* points, int count, Eigen::Vector2d* hull_out);

inline double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace legmotion
