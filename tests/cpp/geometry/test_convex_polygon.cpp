// Properties of ConvexPolygon and minkowski_sum against brute force on random polygons.
#include "legmotion/geometry/convex_polygon.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "fixtures/soles.hpp"

using namespace legmotion;
using Eigen::Vector2d;
using legmotion::testing::hrp2_sole;

namespace {

ConvexPolygon random_polygon(std::mt19937& rng, double scale) {
  return legmotion::testing::random_polygon(rng, scale, 12, 1e-3 * scale * scale);
}

// Separating axis test for two closed convex polygons.
bool sat_intersect(const ConvexPolygon& a, const ConvexPolygon& b) {
  auto separated_by = [](const ConvexPolygon& p, const ConvexPolygon& q) {
    for (int i = 0; i < p.size(); ++i) {
      const Vector2d n = p.edge_normal(i);
      const double p_max = n.dot(p.vertex(i));  // p lies at or below this along n
      double q_min = INFINITY;
      for (int j = 0; j < q.size(); ++j) q_min = std::min(q_min, n.dot(q.vertex(j)));
      if (q_min > p_max) return true;
    }
    return false;
  };
  return !separated_by(a, b) && !separated_by(b, a);
}

// Boundary distance by dense sampling of the edges.
double sampled_boundary_distance(const ConvexPolygon& poly, const Vector2d& p, int per_edge) {
  double best = INFINITY;
  for (int i = 0; i < poly.size(); ++i)
    for (int k = 0; k <= per_edge; ++k) {
      const double t = static_cast<double>(k) / per_edge;
      const Vector2d q = (1 - t) * poly.vertex(i) + t * poly.vertex_cyclic(i + 1);
      best = std::min(best, (q - p).norm());
    }
  return best;
}

void expect_strictly_convex_ccw(const ConvexPolygon& poly) {
  ASSERT_GE(poly.size(), 3);
  for (int i = 0; i < poly.size(); ++i) {
    const Vector2d e1 = poly.vertex_cyclic(i + 1) - poly.vertex(i);
    const Vector2d e2 = poly.vertex_cyclic(i + 2) - poly.vertex_cyclic(i + 1);
    EXPECT_GT(cross2(e1, e2), 0.0) << "vertex " << i + 1;
  }
}

}  // namespace

TEST(ConvexPolygon, HullIsRobustToDuplicatesAndCollinearPoints) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const ConvexPolygon base = random_polygon(rng, 1.0);
    std::vector<Vector2d> pts;
    for (int i = 0; i < base.size(); ++i) {
      pts.push_back(base.vertex(i));
      pts.push_back(base.vertex(i));  // duplicate
      const double t = u(rng);
      pts.push_back((1 - t) * base.vertex(i) + t * base.vertex_cyclic(i + 1));  // on an edge
      pts.push_back(0.5 * (base.vertex(i) + base.vertex_cyclic(i + 2)));       // inside
    }
    std::shuffle(pts.begin(), pts.end(), rng);
    const ConvexPolygon hull = ConvexPolygon::from_points(pts);
    expect_strictly_convex_ccw(hull);
    ASSERT_EQ(hull.size(), base.size());
    EXPECT_NEAR(hull.area(), base.area(), 1e-12);
    for (const auto& p : pts) EXPECT_LE(hull.signed_distance(p), 1e-12);
  }
}

TEST(ConvexPolygon, DegenerateInputThrowsNamingTheField) {
  const std::vector<Vector2d> line = {{0, 0}, {1, 1}, {2, 2}, {1, 1}};
  try {
    ConvexPolygon::from_points(line);
    FAIL() << "collinear points accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "points");
  }
  EXPECT_THROW(hrp2_sole().grown(-0.01), InvalidArgument);
}

TEST(ConvexPolygon, Hrp2SoleIsTheRectangle) {
  const ConvexPolygon sole = hrp2_sole();
  EXPECT_EQ(sole.size(), 4);
  EXPECT_NEAR(sole.area(), 0.217 * 0.138, 1e-12);
  EXPECT_TRUE(sole.contains(Vector2d::Zero()));
  EXPECT_TRUE(sole.contains(Vector2d(0.14, 0.0)));     // closed: boundary included
  EXPECT_FALSE(sole.contains(Vector2d(0.1401, 0.0)));
  EXPECT_NEAR(sole.signed_distance(Vector2d::Zero()), -0.069, 1e-15);
}

TEST(ConvexPolygon, ClosestBoundaryPointAndSignedDistanceMatchSampling) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int trial = 0; trial < 100; ++trial) {
    const ConvexPolygon poly = random_polygon(rng, 1.0);
    for (int k = 0; k < 20; ++k) {
      const Vector2d p(u(rng), u(rng));
      const Vector2d c = poly.closest_boundary_point(p);
      const double d = (c - p).norm();
      // Sampling at 2000 points per edge (edges < 3 m) is within 1.5e-3 m of the true distance.
      const double sampled = sampled_boundary_distance(poly, p, 2000);
      EXPECT_LE(d, sampled + 1e-12);
      EXPECT_GE(d, sampled - 1.5e-3);
      EXPECT_NEAR(std::abs(poly.signed_distance(p)), d, 1e-15);
      EXPECT_EQ(poly.signed_distance(p) < 0.0, poly.contains(p) && d > 0.0);
      // The closest point is on the boundary.
      EXPECT_NEAR(poly.signed_distance(c), 0.0, 1e-12);
    }
  }
}

TEST(ConvexPolygon, TransformAndInversionMapMembership) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.2, 1.2), yaw(-M_PI, M_PI);
  for (int trial = 0; trial < 100; ++trial) {
    const ConvexPolygon poly = random_polygon(rng, 1.0);
    const Pose2 pose{u(rng), u(rng), yaw(rng)};
    const ConvexPolygon moved = poly.transformed(pose);
    const ConvexPolygon inv = poly.inverted();
    expect_strictly_convex_ccw(moved);
    expect_strictly_convex_ccw(inv);
    const Eigen::Rotation2Dd R(pose.yaw);
    for (int k = 0; k < 50; ++k) {
      const Vector2d p(u(rng), u(rng));
      if (std::abs(poly.signed_distance(p)) < 1e-9) continue;
      EXPECT_EQ(poly.contains(p), moved.contains(R * p + Vector2d(pose.x, pose.y)));
      EXPECT_EQ(poly.contains(p), inv.contains(-p));
    }
  }
}

TEST(ConvexPolygon, GrownContainsTheMarginBandAndIsConservativeAtCorners) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-2.0, 2.0), m(0.0, 0.3);
  for (int trial = 0; trial < 100; ++trial) {
    const ConvexPolygon poly = random_polygon(rng, 1.0);
    const double margin = m(rng);
    const ConvexPolygon big = poly.grown(margin);
    expect_strictly_convex_ccw(big);
    // Each edge of the grown polygon is its original edge's line moved out by exactly margin.
    for (int i = 0; i < poly.size(); ++i) {
      const Vector2d n = poly.edge_normal(i);
      EXPECT_NEAR(n.dot(big.vertex(i) - poly.vertex(i)), margin, 1e-12);
      EXPECT_NEAR(n.dot(big.vertex_cyclic(i + 1) - poly.vertex(i)), margin, 1e-12);
    }
    // Every point within the margin of the polygon is inside the grown one.
    for (int k = 0; k < 200; ++k) {
      const Vector2d p(u(rng), u(rng));
      const double d = poly.signed_distance(p);
      if (d <= margin - 1e-12) {
        EXPECT_TRUE(big.contains(p));
      }
    }
    // Every vertex of the grown polygon is at least margin away from the original polygon.
    for (int i = 0; i < big.size(); ++i) EXPECT_GE(poly.signed_distance(big.vertex(i)), margin - 1e-12);
  }
}

TEST(ConvexPolygon, SegmentCrossesInteriorMatchesSampling) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  int crossing = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const ConvexPolygon poly = random_polygon(rng, 1.0);
    for (int k = 0; k < 20; ++k) {
      const Vector2d a(u(rng), u(rng)), b(u(rng), u(rng));
      bool sampled = false;
      double deepest = 0.0;
      for (int s = 1; s < 4000; ++s) {
        const double d = poly.signed_distance(a + (b - a) * (s / 4000.0));
        deepest = std::min(deepest, d);
      }
      sampled = deepest < -1e-9;
      // Skip segments that only graze the interior by less than the sampling resolution.
      if (deepest > -1e-3 && deepest < 0.0) continue;
      EXPECT_EQ(poly.segment_crosses_interior(a, b), sampled);
      crossing += sampled;
    }
  }
  EXPECT_GT(crossing, 100);
  // Sliding along an edge or touching a corner is not crossing.
  const ConvexPolygon sole = hrp2_sole();
  EXPECT_FALSE(sole.segment_crosses_interior({-1.0, 0.069}, {1.0, 0.069}));
  EXPECT_FALSE(sole.segment_crosses_interior({0.14, 0.069}, {1.0, 1.0}));
  EXPECT_TRUE(sole.segment_crosses_interior({-1.0, 0.0}, {1.0, 0.0}));
}

TEST(MinkowskiSum, EqualsHullOfPairwiseSums) {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 300; ++trial) {
    const ConvexPolygon a = random_polygon(rng, 1.0);
    const ConvexPolygon b = random_polygon(rng, 0.5);
    const ConvexPolygon sum = minkowski_sum(a, b);
    std::vector<Vector2d> sums;
    for (int i = 0; i < a.size(); ++i)
      for (int j = 0; j < b.size(); ++j) sums.push_back(a.vertex(i) + b.vertex(j));
    const ConvexPolygon brute = ConvexPolygon::from_points(sums);
    expect_strictly_convex_ccw(sum);
    EXPECT_LE(sum.size(), a.size() + b.size());
    ASSERT_EQ(sum.size(), brute.size());
    EXPECT_NEAR(sum.area(), brute.area(), 1e-12);
    for (int i = 0; i < brute.size(); ++i) EXPECT_LT(std::abs(sum.signed_distance(brute.vertex(i))), 1e-12);
  }
  // Parallel edges merge: rectangle (+) rectangle is a rectangle.
  const ConvexPolygon r = hrp2_sole();
  const ConvexPolygon rr = minkowski_sum(r, r.inverted());
  EXPECT_EQ(rr.size(), 4);
  EXPECT_NEAR(rr.area(), 4 * r.area(), 1e-12);
}

TEST(MinkowskiSum, ContainsExactlyTheOffsetsAtWhichTheSolesIntersect) {
  // o is in A (+) (-R B) iff A and o + R B intersect: checked with SAT at sampled offsets.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI), u(-2.0, 2.0);
  int inside = 0, outside = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const ConvexPolygon a = trial % 4 == 0 ? hrp2_sole().grown(0.03) : random_polygon(rng, 1.0);
    const ConvexPolygon b = trial % 4 == 0 ? hrp2_sole() : random_polygon(rng, 0.7);
    const double th = yaw(rng);
    const ConvexPolygon region = minkowski_sum(a, b.transformed({0, 0, th}).inverted());
    const double scale = trial % 4 == 0 ? 0.3 : 1.0;
    for (int k = 0; k < 100; ++k) {
      const Vector2d o = scale * Vector2d(u(rng), u(rng));
      if (std::abs(region.signed_distance(o)) < 1e-9) continue;
      const bool hit = sat_intersect(a, b.transformed({o.x(), o.y(), th}));
      EXPECT_EQ(region.contains(o), hit) << "trial " << trial;
      (hit ? inside : outside)++;
    }
  }
  EXPECT_GT(inside, 2000);
  EXPECT_GT(outside, 2000);
}
