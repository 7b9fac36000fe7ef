// Shortest paths around the forbidden region and their choice by the outside half-line.
#include "legmotion/swing/swing_path.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <vector>

#include "fixtures/soles.hpp"

using namespace legmotion;
using Eigen::Vector2d;
using legmotion::testing::hrp2_sole;

namespace {

std::vector<Vector2d> vertices(const SwingPath& p) {
  std::vector<Vector2d> v;
  for (int i = 0; i < p.size(); ++i) v.push_back(p.vertex(i));
  return v;
}

double length(const std::vector<Vector2d>& v) {
  double s = 0;
  for (std::size_t i = 1; i < v.size(); ++i) s += (v[i] - v[i - 1]).norm();
  return s;
}

bool enters(const ConvexPolygon& region, const std::vector<Vector2d>& v, std::size_t from,
            std::size_t to) {
  for (std::size_t i = from + 1; i < to; ++i)
    if (region.segment_crosses_interior(v[i - 1], v[i], 1e-9)) return true;
  return false;
}

// Total angle swept around c: two paths with the same ends are homotopic in the plane minus a
// convex set containing c iff they sweep the same angle.
double swept_angle(const std::vector<Vector2d>& v, const Vector2d& c) {
  double s = 0;
  for (std::size_t i = 1; i < v.size(); ++i) {
    const Vector2d a = v[i - 1] - c, b = v[i] - c;
    s += std::atan2(cross2(a, b), a.dot(b));
  }
  return s;
}

Vector2d centroid(const ConvexPolygon& p) {
  Vector2d c = Vector2d::Zero();
  for (int i = 0; i < p.size(); ++i) c += p.vertex(i);
  return c / p.size();
}

// The forbidden region of the nominal test: HRP-2 soles, 3 cm margin, support left foot at the
// origin, swing foot at yaw 0.
ConvexPolygon nominal_region(const Pose2& support = {}, double yaw = 0.0) {
  return forbidden_region(support, yaw, hrp2_sole(), 0.03);
}

}  // namespace

TEST(SwingPath, DivideIsTheArcLengthParametrisation) {
  SwingPath p;
  p.push_back({0, 0});
  p.push_back({1, 0});
  p.push_back({1, 0});  // repeated vertex ignored
  p.push_back({1, 2});
  ASSERT_EQ(p.size(), 3);
  EXPECT_DOUBLE_EQ(p.length(), 3.0);
  EXPECT_EQ(p.divide(0.0), Vector2d(0, 0));
  EXPECT_EQ(p.divide(1.0), Vector2d(1, 2));  // exactly the end
  EXPECT_EQ(p.divide(7.0), Vector2d(1, 2));
  for (int k = 0; k <= 30; ++k) {
    const double r = k / 30.0;
    const Vector2d q = divide(p, r);
    const double s = r * 3.0;
    const Vector2d expected = s <= 1.0 ? Vector2d(s, 0) : Vector2d(1, s - 1.0);
    EXPECT_NEAR((q - expected).norm(), 0.0, 1e-15);
  }
}

TEST(SwingPath, HalfLineCrossing) {
  SwingPath p;
  p.push_back({-1, 1});
  p.push_back({1, 1});
  EXPECT_TRUE(p.crosses_half_line({0, 0}, {0, 1}));
  EXPECT_FALSE(p.crosses_half_line({0, 0}, {0, -1}));
  EXPECT_FALSE(p.crosses_half_line({0, 2}, {0, 1}));
  SwingPath q;  // collinear with the half-line
  q.push_back({0, 3});
  q.push_back({0, 5});
  EXPECT_TRUE(q.crosses_half_line({0, 0}, {0, 1}));
  EXPECT_FALSE(q.crosses_half_line({0, 0}, {0, -1}));
}

TEST(SwingPath, PathsAvoidTheInteriorAndAreShortestInTheirClass) {
  // Against sampled polylines (1-3 random via points) that avoid the interior: each candidate is
  // no longer than any sampled path sweeping the same angle around the region (same homotopy
  // class), and the shorter candidate is no longer than any sampled path.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  std::uniform_int_distribution<int> vias(1, 3);
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const ConvexPolygon region = legmotion::testing::random_polygon(rng, 1.0, 10, 0.05);
    Vector2d s, g;
    do s = Vector2d(u(rng), u(rng)); while (region.contains(s));
    do g = Vector2d(u(rng), u(rng)); while (region.contains(g));
    SwingPath ccw, cw;
    shortest_paths(region, s, g, ccw, cw);
    const auto a = vertices(ccw), b = vertices(cw);
    ASSERT_EQ(a.front(), s);
    ASSERT_EQ(a.back(), g);
    ASSERT_EQ(b.front(), s);
    ASSERT_EQ(b.back(), g);
    EXPECT_FALSE(enters(region, a, 0, a.size()));
    EXPECT_FALSE(enters(region, b, 0, b.size()));
    const Vector2d c = centroid(region);
    const double sweep_a = swept_angle(a, c), sweep_b = swept_angle(b, c);
    const double shortest = std::min(ccw.length(), cw.length());
    if (!region.segment_crosses_interior(s, g)) {
      EXPECT_NEAR(shortest, (g - s).norm(), 1e-12);
    }
    for (int k = 0; k < 200; ++k) {
      std::vector<Vector2d> sample = {s};
      const int n = vias(rng);
      for (int i = 0; i < n; ++i) sample.push_back(Vector2d(u(rng), u(rng)));
      sample.push_back(g);
      if (enters(region, sample, 0, sample.size())) continue;
      const double len = length(sample);
      const double sweep = swept_angle(sample, c);
      EXPECT_LE(shortest, len + 1e-12);
      if (std::abs(sweep - sweep_a) < 1e-6) {
        EXPECT_LE(ccw.length(), len + 1e-12);
      }
      if (std::abs(sweep - sweep_b) < 1e-6) {
        EXPECT_LE(cw.length(), len + 1e-12);
      }
      ++compared;
    }
  }
  EXPECT_GT(compared, 10000);
}

TEST(SwingPath, InsideStartAndGoalAreJoinedToTheClosestBoundaryPoint) {
  const ConvexPolygon region = nominal_region();
  const Vector2d s(-0.2, -0.12), g(0.22, 0.1);  // both inside
  ASSERT_TRUE(region.contains_strictly(s) && region.contains_strictly(g));
  SwingPath ccw, cw;
  shortest_paths(region, s, g, ccw, cw);
  for (const SwingPath* p : {&ccw, &cw}) {
    const auto v = vertices(*p);
    ASSERT_GE(v.size(), 4u);
    EXPECT_EQ(v.front(), s);
    EXPECT_EQ(v.back(), g);
    EXPECT_NEAR((v[1] - region.closest_boundary_point(s)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((v[v.size() - 2] - region.closest_boundary_point(g)).norm(), 0.0, 1e-15);
    EXPECT_FALSE(enters(region, v, 1, v.size() - 1));  // only the first and last segments enter
  }
}

TEST(SwingPath, DegenerateCases) {
  const ConvexPolygon region = nominal_region();
  SwingPath ccw, cw;
  // start == goal
  shortest_paths(region, {0.3, 0.0}, {0.3, 0.0}, ccw, cw);
  EXPECT_EQ(ccw.length(), 0.0);
  EXPECT_EQ(cw.length(), 0.0);
  // Along an edge of the region (collinear with it) the straight segment is free.
  const Vector2d a = region.vertex(0), b = region.vertex(1);
  const Vector2d s = a + 0.2 * (b - a), g = a + 0.7 * (b - a);
  shortest_paths(region, s, g, ccw, cw);
  EXPECT_NEAR(std::min(ccw.length(), cw.length()), (g - s).norm(), 1e-12);
  EXPECT_FALSE(enters(region, vertices(ccw), 0, ccw.size()));
  EXPECT_FALSE(enters(region, vertices(cw), 0, cw.size()));
  // Both on the boundary, on opposite sides: the two ways around, perimeter in total.
  const Vector2d left = region.closest_boundary_point({0.0, 1.0});
  const Vector2d right = region.closest_boundary_point({0.0, -1.0});
  shortest_paths(region, left, right, ccw, cw);
  EXPECT_NEAR(ccw.length() + cw.length(), region.perimeter(), 1e-12);
  // Goal in the start's shadow of the region: straight.
  shortest_paths(region, {-1.0, 0.0}, {-0.5, 0.0}, ccw, cw);
  EXPECT_NEAR(ccw.length(), 0.5, 1e-15);
  EXPECT_NEAR(cw.length(), 0.5, 1e-15);
  // Exactly on a region vertex.
  shortest_paths(region, region.vertex(2), {1.0, 1.0}, ccw, cw);
  EXPECT_FALSE(enters(region, vertices(ccw), 0, ccw.size()));
  EXPECT_FALSE(enters(region, vertices(cw), 0, cw.size()));
}

TEST(SwingPath, ChoiceNeverCrossesTheOutsideHalfLineInFig9Cases) {
  // Support left foot at the origin (outside: +y), the right foot swings from behind-right
  // (nominal stance 0.19 m) to landings ahead at lateral positions from normal to crossed (moved
// out of the region as Section V-A does);
  // also mirrored (support right foot, outside -y) and with a rotated support.
  const ConvexPolygon sole = hrp2_sole();
  const double landing_y[] = {-0.25, -0.19, -0.12, -0.05, 0.0, 0.05, 0.1};
  const double landing_x[] = {0.1, 0.25, 0.3};
  const double support_yaw[] = {0.0, 0.3, -0.4};
  int choice_mattered = 0;
  for (double th : support_yaw) {
    for (int mirror = 0; mirror < 2; ++mirror) {
      const double sgn = mirror ? -1.0 : 1.0;
      const Side support_side = mirror ? Side::Right : Side::Left;
      const Pose2 support{0.0, 0.0, sgn * th};
      const Eigen::Rotation2Dd R(support.yaw);
      const Vector2d origin(support.x, support.y);
      const Vector2d dir = outside_direction(support_side, support);
      EXPECT_NEAR((dir - sgn * (R * Vector2d::UnitY())).norm(), 0.0, 1e-15);
      for (double ly : landing_y)
        for (double lx : landing_x) {
          const double yaw = 0.0;
          const ConvexPolygon region = forbidden_region(support, yaw, sole, 0.03);
          const Vector2d s = R * Vector2d(-0.25, sgn * -0.19);
          Vector2d g = R * Vector2d(lx, sgn * ly);
          if (region.contains(g)) g = region.closest_boundary_point(g) + 1e-6 * (g - origin).normalized();
          SwingPath p[2];
          shortest_paths(region, s, g, p[0], p[1]);
          const int k = choose_path(p[0], p[1], origin, dir);
          EXPECT_FALSE(p[k].crosses_half_line(origin, dir)) << "landing " << lx << ", " << ly;
          // When the straight segment is blocked the other way around crosses the half-line.
          if (region.segment_crosses_interior(s, g)) {
            EXPECT_TRUE(p[1 - k].crosses_half_line(origin, dir));
          }
          choice_mattered += p[1 - k].crosses_half_line(origin, dir);
        }
    }
  }
  EXPECT_GT(choice_mattered, 50);
}

TEST(SwingPath, DeeplyCrossedStartIsLedAroundTheInsideWhereStraightCrosses) {
  // Fig. 10: the right foot starts crossed behind the left support foot; the straight segment
  // passes the outside half-line, the chosen path goes around the inside.
  const ConvexPolygon region = nominal_region();
  const Vector2d origin(0, 0), dir(0, 1);
  const Vector2d s(-0.26, 0.06), g(0.26, 0.06);
  SwingPath p[2];
  shortest_paths(region, s, g, p[0], p[1]);
  const int k = choose_path(p[0], p[1], origin, dir);
  SwingPath straight;
  straight.push_back(s);
  straight.push_back(g);
  EXPECT_TRUE(straight.crosses_half_line(origin, dir));
  EXPECT_FALSE(p[k].crosses_half_line(origin, dir));
  EXPECT_TRUE(p[1 - k].crosses_half_line(origin, dir));
  EXPECT_GT(p[k].length(), p[1 - k].length());  // the longer way, because of the half-line
  for (int i = 0; i < p[k].size(); ++i) EXPECT_LE(p[k].vertex(i).y(), 0.06 + 1e-12);
}

TEST(SwingPath, ForbiddenRegionIsTheSoleOverlapSet) {
  // Nominal region: support sole grown by 3 cm (+) inverted sole: a 0.494 m x 0.336 m rectangle.
  const ConvexPolygon region = nominal_region();
  EXPECT_EQ(region.size(), 4);
  EXPECT_NEAR(region.area(), (0.217 + 0.06 + 0.217) * (0.138 + 0.06 + 0.138), 1e-12);
  EXPECT_TRUE(region.contains({0.247 - 1e-9, 0.168 - 1e-9}));
  EXPECT_FALSE(region.contains({0.247 + 1e-9, 0.0}));
  EXPECT_FALSE(region.contains({0.0, -0.19}));  // nominal stance is free
}
