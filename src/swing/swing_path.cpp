#include "legmotion/swing/swing_path.hpp"

#include <algorithm>
#include <cmath>

namespace legmotion {

namespace {

// Positions closer than this [m] to the region boundary count as on it.
constexpr double kOnBoundary = 1e-9;

using HullBuffer = std::array<Eigen::Vector2d, ConvexPolygon::kMaxVertices + 3>;

double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                           const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double n2 = d.squaredNorm();
  const double t = n2 > 0.0 ? std::clamp(d.dot(p - a) / n2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

// Puts p on the closed chain hull[0..n): returns its index, inserting it on the edge it lies on
// (within kOnBoundary) if needed; -1 when p is strictly inside the hull.
int locate_on_hull(HullBuffer& hull, int& n, const Eigen::Vector2d& p) {
  for (int i = 0; i < n; ++i) {
    if ((hull[static_cast<std::size_t>(i)] - p).norm() <= kOnBoundary) {
      hull[static_cast<std::size_t>(i)] = p;
      return i;
    }
  }
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = hull[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& b = hull[static_cast<std::size_t>((i + 1) % n)];
    if (distance_to_segment(p, a, b) <= kOnBoundary) {
      if (n >= static_cast<int>(hull.size())) return -1;
      for (int k = n; k > i + 1; --k)
        hull[static_cast<std::size_t>(k)] = hull[static_cast<std::size_t>(k - 1)];
      hull[static_cast<std::size_t>(i + 1)] = p;
      ++n;
      return i + 1;
    }
  }
  return -1;
}

}  // namespace

void SwingPath::push_back(const Eigen::Vector2d& p) {
  if (count_ > 0 && (back() - p).norm() <= 1e-12) return;
  if (count_ >= kMaxVertices) return;
  vertices_[static_cast<std::size_t>(count_++)] = p;
}

double SwingPath::length() const {
  double s = 0.0;
  for (int i = 1; i < count_; ++i) s += (vertex(i) - vertex(i - 1)).norm();
  return s;
}

Eigen::Vector2d SwingPath::divide(double ratio) const {
  if (count_ == 0) return Eigen::Vector2d::Zero();
  if (ratio <= 0.0) return front();
  if (ratio >= 1.0) return back();
  double remaining = ratio * length();
  for (int i = 1; i < count_; ++i) {
    const Eigen::Vector2d d = vertex(i) - vertex(i - 1);
    const double l = d.norm();
    if (remaining <= l) return l > 0.0 ? Eigen::Vector2d(vertex(i - 1) + (remaining / l) * d) : vertex(i);
    remaining -= l;
  }
  return back();
}

bool SwingPath::crosses_half_line(const Eigen::Vector2d& origin,
                                  const Eigen::Vector2d& direction) const {
  const Eigen::Vector2d dir = direction.normalized();
  for (int i = 1; i < count_; ++i) {
    const Eigen::Vector2d& p = vertex(i - 1);
    const Eigen::Vector2d r = vertex(i) - p;
    const double denom = cross2(r, dir);
    const double rn = r.norm();
    if (std::abs(denom) <= 1e-12 * rn) {
      // Parallel: only a collinear overlap meets the half-line.
      if (std::abs(cross2(p - origin, dir)) <= 1e-12 &&
          ((p - origin).dot(dir) >= 0.0 || (vertex(i) - origin).dot(dir) >= 0.0))
        return true;
      continue;
    }
    const double u = cross2(origin - p, dir) / denom;   // along the segment
    const double t = cross2(origin - p, r) / denom;     // along the half-line
    if (u >= 0.0 && u <= 1.0 && t >= 0.0) return true;
  }
  return false;
}

void shortest_paths(const ConvexPolygon& region, const Eigen::Vector2d& start,
                    const Eigen::Vector2d& goal, SwingPath& ccw, SwingPath& cw) {
  ccw.clear();
  cw.clear();
  const Eigen::Vector2d s =
      region.contains_strictly(start, kOnBoundary) ? region.closest_boundary_point(start) : start;
  const Eigen::Vector2d g =
      region.contains_strictly(goal, kOnBoundary) ? region.closest_boundary_point(goal) : goal;
  auto straight = [&](SwingPath& p) {
    p.push_back(start);
    p.push_back(s);
    p.push_back(g);
    p.push_back(goal);
  };
  if ((s - g).norm() <= kOnBoundary || region.empty()) {
    straight(ccw);
    straight(cw);
    return;
  }
  HullBuffer points;
  HullBuffer hull;
  int n = 0;
  for (int i = 0; i < region.size(); ++i) points[static_cast<std::size_t>(n++)] = region.vertex(i);
  points[static_cast<std::size_t>(n++)] = s;
  points[static_cast<std::size_t>(n++)] = g;
  int h = convex_hull(points.data(), n, hull.data());
  int i_s = -1, i_g = -1;
  if (locate_on_hull(hull, h, s) >= 0 && locate_on_hull(hull, h, g) >= 0) {
    for (int k = 0; k < h; ++k) {
      if (hull[static_cast<std::size_t>(k)] == s) i_s = k;
      if (hull[static_cast<std::size_t>(k)] == g) i_g = k;
    }
  }
  if (i_s < 0 || i_g < 0 || i_s == i_g) {
    // One point lies in the other's shadow of the region: the straight segment is free.
    straight(ccw);
    straight(cw);
    return;
  }
  ccw.push_back(start);
  cw.push_back(start);
  for (int k = i_s;; k = (k + 1) % h) {
    ccw.push_back(hull[static_cast<std::size_t>(k)]);
    if (k == i_g) break;
  }
  for (int k = i_s;; k = (k + h - 1) % h) {
    cw.push_back(hull[static_cast<std::size_t>(k)]);
    if (k == i_g) break;
  }
  ccw.push_back(goal);
  cw.push_back(goal);
}

int choose_path(const SwingPath& a, const SwingPath& b, const Eigen::Vector2d& half_line_origin,
                const Eigen::Vector2d& half_line_direction) {
  const bool ca = a.crosses_half_line(half_line_origin, half_line_direction);
  const bool cb = b.crosses_half_line(half_line_origin, half_line_direction);
  if (ca != cb) return ca ? 1 : 0;
  return a.length() <= b.length() ? 0 : 1;
}

Eigen::Vector2d outside_direction(Side support_side, const Pose2& support_sole) {
  const double sign = support_side == Side::Left ? 1.0 : -1.0;
  return sign * Eigen::Vector2d(-std::sin(support_sole.yaw), std::cos(support_sole.yaw));
}

ConvexPolygon forbidden_region(const Pose2& support_sole, double swing_yaw,
                               const ConvexPolygon& sole_polygon, double margin) {
  return forbidden_region(support_sole, swing_yaw, sole_polygon, sole_polygon, margin);
}

ConvexPolygon forbidden_region(const Pose2& support_sole, double swing_yaw, const ConvexPolygon& support_polygon,
                               const ConvexPolygon& swing_polygon, double margin) {
  const ConvexPolygon support = support_polygon.grown(margin).transformed(support_sole);
  const ConvexPolygon swing = swing_polygon.transformed(Pose2{0.0, 0.0, swing_yaw}).inverted();
  return minkowski_sum(support, swing);
}

}  // namespace legmotion
