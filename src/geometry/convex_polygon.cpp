#include "legmotion/geometry/convex_polygon.hpp"

#include <algorithm>
#include <cmath>

namespace legmotion {

namespace {

// Vertices whose turn is below this sine are treated as collinear (removed).
constexpr double kCollinearSine = 1e-12;

bool turns_left(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = b - a;
  const Eigen::Vector2d w = c - a;
  return cross2(u, w) > kCollinearSine * u.norm() * w.norm();
}

// Removes duplicate and collinear vertices of a closed CCW chain in place; returns the new count.
int remove_collinear(Eigen::Vector2d* v, int n) {
  bool changed = true;
  while (changed && n >= 3) {
    changed = false;
    for (int i = 0; i < n && n >= 3; ++i) {
      const Eigen::Vector2d& prev = v[(i + n - 1) % n];
      const Eigen::Vector2d& next = v[(i + 1) % n];
      if (!turns_left(prev, v[i], next)) {
        for (int k = i; k + 1 < n; ++k) v[k] = v[k + 1];
        --n;
        changed = true;
        --i;
      }
    }
  }
  return n;
}

}  // namespace

int convex_hull(Eigen::Vector2d* points, int count, Eigen::Vector2d* hull_out) {
  if (count <= 0) return 0;
  std::sort(points, points + count, [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  });
  // Andrew's monotone chain; non-left turns are popped, so duplicates and collinear points go.
  int k = 0;
  for (int i = 0; i < count; ++i) {
    while (k >= 2 && !turns_left(hull_out[k - 2], hull_out[k - 1], points[i])) --k;
    hull_out[k++] = points[i];
  }
  for (int i = count - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower && !turns_left(hull_out[k - 2], hull_out[k - 1], points[i])) --k;
    hull_out[k++] = points[i];
  }
  k = std::max(1, k - 1);
  if (k == 2 && (hull_out[0] - hull_out[1]).squaredNorm() == 0.0) k = 1;
  return k;
}

ConvexPolygon ConvexPolygon::from_points(const Eigen::Vector2d* points, int count) {
  if (count < 3) throw InvalidArgument("points", "at least 3 points are needed");
  std::vector<Eigen::Vector2d> pts(points, points + count);
  for (const auto& p : pts)
    if (!p.allFinite()) throw InvalidArgument("points", "a point is not finite");
  std::vector<Eigen::Vector2d> hull(static_cast<std::size_t>(count) + 1);
  const int n = convex_hull(pts.data(), count, hull.data());
  if (n < 3) throw InvalidArgument("points", "the points are collinear (zero-area hull)");
  if (n > kMaxVertices) throw InvalidArgument("points", "the hull has more than 32 vertices");
  ConvexPolygon poly;
  for (int i = 0; i < n; ++i) poly.vertices_[static_cast<std::size_t>(i)] = hull[static_cast<std::size_t>(i)];
  poly.count_ = n;
  return poly;
}

ConvexPolygon ConvexPolygon::from_points(const std::vector<Eigen::Vector2d>& points) {
  return from_points(points.data(), static_cast<int>(points.size()));
}

ConvexPolygon ConvexPolygon::rectangle(double x_min, double x_max, double y_min, double y_max) {
  const Eigen::Vector2d pts[4] = {{x_max, y_max}, {x_min, y_max}, {x_min, y_min}, {x_max, y_min}};
  return from_points(pts, 4);
}

const Eigen::Vector2d& ConvexPolygon::vertex_cyclic(int i) const {
  const int k = ((i % count_) + count_) % count_;
  return vertices_[static_cast<std::size_t>(k)];
}

Eigen::Vector2d ConvexPolygon::edge_normal(int i) const {
  const Eigen::Vector2d d = vertex_cyclic(i + 1) - vertex_cyclic(i);
  return Eigen::Vector2d(d.y(), -d.x()).normalized();
}

ConvexPolygon ConvexPolygon::transformed(const Pose2& pose) const {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  ConvexPolygon out;
  out.count_ = count_;
  for (int i = 0; i < count_; ++i) {
    const Eigen::Vector2d& p = vertices_[static_cast<std::size_t>(i)];
    out.vertices_[static_cast<std::size_t>(i)] =
        Eigen::Vector2d(c * p.x() - s * p.y() + pose.x, s * p.x() + c * p.y() + pose.y);
  }
  return out;
}

ConvexPolygon ConvexPolygon::inverted() const {
  ConvexPolygon out;
  out.count_ = count_;
  for (int i = 0; i < count_; ++i)
    out.vertices_[static_cast<std::size_t>(i)] = -vertices_[static_cast<std::size_t>(i)];
  return out;
}

ConvexPolygon ConvexPolygon::grown(double margin) const {
  if (!std::isfinite(margin) || margin < 0.0) throw InvalidArgument("margin", "must be >= 0");
  ConvexPolygon out;
  out.count_ = count_;
  for (int i = 0; i < count_; ++i) {
    const Eigen::Vector2d n1 = edge_normal(i - 1);
    const Eigen::Vector2d n2 = edge_normal(i);
    // The point at distance `margin` from both offset edge lines: (n1 + n2) m / (1 + n1.n2).
    out.vertices_[static_cast<std::size_t>(i)] =
        vertices_[static_cast<std::size_t>(i)] + margin * (n1 + n2) / (1.0 + n1.dot(n2));
  }
  return out;
}

bool ConvexPolygon::contains(const Eigen::Vector2d& p) const {
  if (count_ == 0) return false;
  for (int i = 0; i < count_; ++i) {
    const Eigen::Vector2d& a = vertex(i);
    if (cross2(vertex_cyclic(i + 1) - a, p - a) < 0.0) return false;
  }
  return true;
}

bool ConvexPolygon::contains_strictly(const Eigen::Vector2d& p, double tolerance) const {
  if (count_ == 0) return false;
  for (int i = 0; i < count_; ++i)
    if (edge_normal(i).dot(p - vertex(i)) >= -tolerance) return false;
  return true;
}

int ConvexPolygon::closest_edge(const Eigen::Vector2d& p) const {
  int best = 0;
  double best_d2 = INFINITY;
  for (int i = 0; i < count_; ++i) {
    const Eigen::Vector2d& a = vertex(i);
    const Eigen::Vector2d d = vertex_cyclic(i + 1) - a;
    const double t = std::clamp(d.dot(p - a) / d.squaredNorm(), 0.0, 1.0);
    const double d2 = (a + t * d - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  return best;
}

Eigen::Vector2d ConvexPolygon::closest_boundary_point(const Eigen::Vector2d& p) const {
  if (count_ == 0) return p;
  const int i = closest_edge(p);
  const Eigen::Vector2d& a = vertex(i);
  const Eigen::Vector2d d = vertex_cyclic(i + 1) - a;
  const double t = std::clamp(d.dot(p - a) / d.squaredNorm(), 0.0, 1.0);
  return a + t * d;
}

double ConvexPolygon::signed_distance(const Eigen::Vector2d& p) const {
  const double d = (closest_boundary_point(p) - p).norm();
  return contains(p) ? -d : d;
}

bool ConvexPolygon::segment_crosses_interior(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                             double tolerance) const {
  // Cyrus-Beck clipping against the polygon shrunk by `tolerance`.
  double t_in = 0.0, t_out = 1.0;
  const Eigen::Vector2d d = b - a;
  for (int i = 0; i < count_; ++i) {
    const Eigen::Vector2d n = edge_normal(i);
    const double f0 = n.dot(a - vertex(i)) + tolerance;  // inside where f0 + t * fd < 0
    const double fd = n.dot(d);
    if (fd == 0.0) {
      if (f0 >= 0.0) return false;
    } else if (fd < 0.0) {
      t_in = std::max(t_in, -f0 / fd);
    } else {
      t_out = std::min(t_out, -f0 / fd);
    }
    if (t_in >= t_out) return false;
  }
  return t_in < t_out;
}

double ConvexPolygon::area() const {
  double s = 0.0;
  for (int i = 0; i < count_; ++i) s += cross2(vertex(i), vertex_cyclic(i + 1));
  return 0.5 * s;
}

double ConvexPolygon::perimeter() const {
  double s = 0.0;
  for (int i = 0; i < count_; ++i) s += (vertex_cyclic(i + 1) - vertex(i)).norm();
  return s;
}

ConvexPolygon minkowski_sum(const ConvexPolygon& a, const ConvexPolygon& b) {
  if (a.empty()) throw InvalidArgument("a", "empty polygon");
  if (b.empty()) throw InvalidArgument("b", "empty polygon");
  const int n = a.size(), m = b.size();
  // Both edge sequences start at the lowest (then leftmost) vertex, so they are sorted by the
  // same polar angle origin and merge like two sorted lists.
  auto lowest = [](const ConvexPolygon& p) {
    int k = 0;
    for (int i = 1; i < p.size(); ++i) {
      const Eigen::Vector2d& v = p.vertex(i);
      const Eigen::Vector2d& w = p.vertex(k);
      if (v.y() < w.y() || (v.y() == w.y() && v.x() < w.x())) k = i;
    }
    return k;
  };
  const int ia = lowest(a), ib = lowest(b);
  std::array<Eigen::Vector2d, 2 * ConvexPolygon::kMaxVertices + 2> buf;
  int count = 0;
  int i = 0, j = 0;
  while (i < n || j < m) {
    buf[static_cast<std::size_t>(count++)] = a.vertex_cyclic(ia + i) + b.vertex_cyclic(ib + j);
    const Eigen::Vector2d ea = a.vertex_cyclic(ia + i + 1) - a.vertex_cyclic(ia + i);
    const Eigen::Vector2d eb = b.vertex_cyclic(ib + j + 1) - b.vertex_cyclic(ib + j);
    const double c = cross2(ea, eb);
    if (j >= m || (i < n && c >= 0.0)) {
      ++i;
      if (j < m && c == 0.0) ++j;
    } else {
      ++j;
    }
  }
  count = remove_collinear(buf.data(), count);
  if (count > ConvexPolygon::kMaxVertices)
    throw InvalidArgument("b", "the Minkowski sum has more than 32 vertices");
  ConvexPolygon out;
  for (int k = 0; k < count; ++k)
    out.vertices_[static_cast<std::size_t>(k)] = buf[static_cast<std::size_t>(k)];
  out.count_ = count;
  return out;
}

}  // namespace legmotion
