// Section V-A minimum translation against brute force (SAT on the soles), and Eq. (10)-(11).
#include "legmotion/landing/landing_modifier.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/soles.hpp"

using namespace legmotion;
using Eigen::Vector2d;
using legmotion::testing::hrp2_sole;
using legmotion::testing::random_polygon;

namespace {

constexpr double kMargin = 0.03;

bool sat_intersect(const ConvexPolygon& a, const ConvexPolygon& b) {
  auto separated_by = [](const ConvexPolygon& p, const ConvexPolygon& q) {
    for (int i = 0; i < p.size(); ++i) {
      const Vector2d n = p.edge_normal(i);
      const double p_max = n.dot(p.vertex(i));
      double q_min = INFINITY;
      for (int j = 0; j < q.size(); ++j) q_min = std::min(q_min, n.dot(q.vertex(j)));
      if (q_min > p_max) return true;
    }
    return false;
  };
  return !separated_by(a, b) && !separated_by(b, a);
}

// The soles (support grown by the margin) overlap with the swing sole at `landing`.
bool soles_overlap(const Pose2& support, const Pose2& landing, const ConvexPolygon& sole) {
  return sat_intersect(sole.grown(kMargin).transformed(support), sole.transformed(landing));
}

}  // namespace

TEST(LandingModifier, MinimumTranslationRemovesTheOverlapAndIsMinimal) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(-0.3, 0.3), yaw(-M_PI, M_PI), unit(0.0, 1.0);
  int modified = 0, untouched = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const ConvexPolygon sole =
        trial % 2 ? hrp2_sole() : random_polygon(rng, 0.15, 8, 0.002, /*must_contain_origin=*/true);
    const Pose2 support{u(rng), u(rng), yaw(rng)};
    const Pose2 landing{support.x + u(rng), support.y + u(rng), yaw(rng)};
    const OverlapResult r = resolve_overlap(support, landing, sole, kMargin);
    EXPECT_EQ(r.landing.yaw, landing.yaw);
    const bool overlapping = soles_overlap(support, landing, sole);
    EXPECT_EQ(r.modified, overlapping);
    if (!r.modified) {
      EXPECT_EQ(r.translation.norm(), 0.0);
      EXPECT_EQ(r.landing.x, landing.x);
      EXPECT_EQ(r.landing.y, landing.y);
      ++untouched;
      continue;
    }
    ++modified;
    EXPECT_NEAR(r.landing.x - landing.x, r.translation.x(), 1e-15);
    EXPECT_NEAR(r.landing.y - landing.y, r.translation.y(), 1e-15);
    // Removes the overlap.
    EXPECT_FALSE(soles_overlap(support, r.landing, sole));
    // Minimal: no sampled shorter translation (any direction) removes it.
    const double len = r.translation.norm() - 2 * kOverlapEpsilon;
    for (int k = 0; k < 300; ++k) {
      const double th = 2 * M_PI * unit(rng);
      const double l = len * std::sqrt(unit(rng));
      const Pose2 moved{landing.x + l * std::cos(th), landing.y + l * std::sin(th), landing.yaw};
      EXPECT_TRUE(soles_overlap(support, moved, sole)) << "shorter translation " << l << " < " << len;
    }
  }
  EXPECT_GT(modified, 100);
  EXPECT_GT(untouched, 50);
}

TEST(LandingModifier, OnTheBoundaryIsPushedOutStrictly) {
  const ConvexPolygon sole = hrp2_sole();
  // Touching soles side by side: lateral offset 0.138 + 0.03 exactly.
  const Pose2 support{0, 0, 0};
  const Pose2 landing{0.0, -(0.138 + kMargin), 0.0};
  const OverlapResult r = resolve_overlap(support, landing, sole, kMargin);
  EXPECT_TRUE(r.modified);
  EXPECT_NEAR(r.translation.norm(), kOverlapEpsilon, 1e-12);
  EXPECT_LT(r.translation.y(), 0.0);
  const OverlapResult again = resolve_overlap(support, r.landing, sole, kMargin);
  EXPECT_FALSE(again.modified);
  // The nominal stance (0.19 m) does not overlap.
  EXPECT_FALSE(resolve_overlap(support, {0.0, -0.19, 0.0}, sole, kMargin).modified);
}

TEST(LandingModifier, RelaxationFeedbackIsEq10And11InTheSupportFrame) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0), yaw(-M_PI, M_PI);
  const double dt = 0.005;
  for (int trial = 0; trial < 100; ++trial) {
    const Pose2 landing{u(rng), u(rng), yaw(rng)};
    const double support_yaw = yaw(rng);
    const Vector2d e(u(rng), u(rng));
    const Pose2 out = apply_relaxation_feedback(landing, support_yaw, e, dt);
    EXPECT_EQ(out.yaw, landing.yaw);
    // In the support frame the landing moved by exactly -e dt.
    const Vector2d d = Eigen::Rotation2Dd(-support_yaw) * Vector2d(out.x - landing.x, out.y - landing.y);
    EXPECT_NEAR((d + e * dt).norm(), 0.0, 1e-15);
  }
  // Support facing +y: e_x (its forward) moves the landing along -y in the world.
  const Pose2 out = apply_relaxation_feedback({0, 0, 0}, M_PI / 2, {1.0, 0.0}, dt);
  EXPECT_NEAR(out.x, 0.0, 1e-15);
  EXPECT_NEAR(out.y, -dt, 1e-15);
}

TEST(LandingModifier, InitialFootstepsLikeFig11) {
  // Wide step turning: the left foot opens 55 deg, the right closes 55 deg, the left aligns; the
  // requested footprints overlap (Fig. 11 left) and come out free with the 3 cm gap.
  const ConvexPolygon sole = hrp2_sole();
  const double a = 55.0 * M_PI / 180.0;
  FootstepPlan plan({0.0, 0.095, 0.0}, {0.0, -0.095, 0.0}, 1.0, 1.0);
  Footstep s;
  s.side = Side::Left;
  s.pose = {0.0, 0.095, a};
  plan.push_back(s);
  s.side = Side::Right;
  s.pose = {0.05, 0.0, a};  // closes onto the left foot: overlaps
  plan.push_back(s);
  s.side = Side::Left;
  s.pose = {-0.05, 0.12, a};  // parallel, overlapping
  plan.push_back(s);
  int overlapping = 0;
  for (std::size_t i = 0; i < plan.size(); ++i)
    overlapping += soles_overlap(plan.foot_before_step(i, other(plan[i].side)), plan[i].pose, sole);
  EXPECT_GE(overlapping, 2);
  const std::size_t n = resolve_plan_overlaps(plan, sole, kMargin);
  // Moving one landing moves the next step's support, so the count may differ from `overlapping`.
  EXPECT_GE(n, 1u);
  for (std::size_t i = 0; i < plan.size(); ++i)
    EXPECT_FALSE(soles_overlap(plan.foot_before_step(i, other(plan[i].side)), plan[i].pose, sole));
}

TEST(LandingModifier, DoesNotAllocate) {
  const ConvexPolygon sole = hrp2_sole();
  legmotion::testing::ScopedAllocationCount counting;
  double sum = 0;
  for (int k = 0; k < 1000; ++k) {
    const OverlapResult r = resolve_overlap({0, 0, 0.1}, {0.001 * k - 0.5, -0.1, 0.3}, sole, kMargin);
    sum += r.translation.norm();
    sum += apply_relaxation_feedback(r.landing, 0.1, {0.1, 0.2}, 0.005).x;
  }
  EXPECT_EQ(counting.stop().total(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}
