#include "legmotion/cog/zmp_reference.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

using namespace legmotion;

namespace {

Eigen::Vector2d xy(const Pose2& p) { return Eigen::Vector2d(p.x, p.y); }

/// Alternating steps starting with the right foot, turning by `turn` per step.
FootstepPlan walking_plan(int n, double stride, double turn = 0.0) {
  FootstepPlan plan(Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}, 1.0, 1.0);
  for (int k = 0; k < n; ++k) {
    Footstep f;
    f.side = k % 2 == 0 ? Side::Right : Side::Left;
    const double yaw = turn * (k + 1);
    const double lateral = f.side == Side::Left ? 0.095 : -0.095;
    f.pose = Pose2{stride * (k + 1) - std::sin(yaw) * lateral, std::cos(yaw) * lateral, yaw};
    f.single_support = 0.7 + 0.05 * (k % 3);
    f.double_support = 0.1 + 0.05 * (k % 2);
    plan.push_back(f);
  }
  return plan;
}

/// Every transfer of the timeline written out from the plan's public queries:
/// (t_a, t_b, from, to).
struct Transfer {
  double t_a, t_b;
  Eigen::Vector2d from, to;
};

std::vector<Transfer> transfers(const FootstepPlan& plan) {
  std::vector<Transfer> out;
  const std::size_t n = plan.size();
  auto support = [&](std::size_t i) { return xy(plan.foot_before_step(i, other(plan[i].side))); };
  const Eigen::Vector2d c0 = 0.5 * (xy(plan.start(Side::Left)) + xy(plan.start(Side::Right)));
  const Eigen::Vector2d cf = 0.5 * (xy(plan.foot_before_step(n, Side::Left)) +
                                    xy(plan.foot_before_step(n, Side::Right)));
  const double t0 = plan.initial_double_support();
  out.push_back({0.5 * t0, t0, c0, support(0)});
  for (std::size_t i = 0; i < n; ++i) {
    const double t_land = plan.landing_time(i);
    out.push_back({t_land, t_land + plan[i].double_support, support(i),
                   i + 1 < n ? support(i + 1) : cf});
  }
  return out;
}

}  // namespace

TEST(ZmpReference, TransferProfileIsMinimumJerk) {
  const double h = 1e-5;
  EXPECT_DOUBLE_EQ(ZmpReference::transfer_profile(0.0), 0.0);
  EXPECT_DOUBLE_EQ(ZmpReference::transfer_profile(1.0), 1.0);
  EXPECT_DOUBLE_EQ(ZmpReference::transfer_profile(-3.0), 0.0);
  EXPECT_DOUBLE_EQ(ZmpReference::transfer_profile(7.0), 1.0);
  // Rate and acceleration vanish at both ends (one-sided differences, O(h^2) and O(h)).
  for (double end : {0.0, 1.0}) {
    const double dir = end == 0.0 ? 1.0 : -1.0;
    const double s0 = ZmpReference::transfer_profile(end);
    const double s1 = ZmpReference::transfer_profile(end + dir * h);
    const double s2 = ZmpReference::transfer_profile(end + 2 * dir * h);
    EXPECT_LT(std::abs(s1 - s0) / h, 1e-8);
    EXPECT_LT(std::abs(s2 - 2 * s1 + s0) / (h * h), 1e-3);
  }
  // Monotone and point-symmetric about (1/2, 1/2); peak rate 15/8.
  double previous = 0.0, peak_rate = 0.0;
  for (int i = 1; i <= 1000; ++i) {
    const double tau = i / 1000.0;
    const double s = ZmpReference::transfer_profile(tau);
    EXPECT_GE(s, previous);
    EXPECT_NEAR(s, 1.0 - ZmpReference::transfer_profile(1.0 - tau), 1e-14);
    peak_rate = std::max(peak_rate, (s - previous) * 1000.0);
    previous = s;
  }
  EXPECT_NEAR(peak_rate, 15.0 / 8.0, 1e-5);
}

TEST(ZmpReference, StandsAtTheStartCentreThenMovesToTheFirstSupport) {
  const FootstepPlan plan = walking_plan(4, 0.2);
  const ZmpReference zmp(&plan);
  const Eigen::Vector2d c0(0.0, 0.0);
  for (double t = -0.1; t < 0.5; t += 0.01) EXPECT_EQ(zmp.at(t), c0) << t;
  const Eigen::Vector2d s0 = xy(plan.start(Side::Left));  // step 0 swings the right foot
  EXPECT_LT((zmp.at(1.0 - 1e-9) - s0).norm(), 1e-9);
  EXPECT_LT((zmp.at(0.75) - 0.5 * (c0 + s0)).norm(), 1e-12);  // symmetric profile: halfway
}

TEST(ZmpReference, SingleSupportIsAtTheSupportSoleOrigin) {
  const FootstepPlan plan = walking_plan(6, 0.2, 0.3);
  const ZmpReference zmp(&plan);
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const Eigen::Vector2d support = xy(plan.foot_before_step(i, other(plan[i].side)));
    EXPECT_EQ(zmp.support_position(i), support);
    for (double f = 0.0; f < 1.0; f += 0.05) {
      const double t = plan.step_start(i) + f * plan[i].single_support;
      EXPECT_EQ(zmp.at(t), support) << "step " << i << " t " << t;
    }
  }
}

TEST(ZmpReference, DoubleSupportsFollowTheTransfersAndEndAtTheFinalCentre) {
  const FootstepPlan plan = walking_plan(5, 0.25, -0.2);
  const ZmpReference zmp(&plan);
  for (const Transfer& tr : transfers(plan)) {
    for (double f = 0.0; f < 1.0; f += 0.1) {
      const double t = tr.t_a + f * (tr.t_b - tr.t_a);
      const Eigen::Vector2d expected = tr.from + ZmpReference::transfer_profile(f) * (tr.to - tr.from);
      EXPECT_LT((zmp.at(t) - expected).norm(), 1e-12) << t;
    }
  }
  const Eigen::Vector2d cf = 0.5 * (xy(plan.foot_before_step(5, Side::Left)) +
                                    xy(plan.foot_before_step(5, Side::Right)));
  EXPECT_EQ(zmp.final_center(), cf);
  const double t_final = plan.end_time() - plan.final_double_support();
  for (double t = t_final; t < plan.end_time() + 2.0; t += 0.05) EXPECT_EQ(zmp.at(t), cf) << t;
}

// Continuity over the whole timeline: |p(t + h) - p(t)| <= v_max h with
// v_max = (15/8) max_transfer |to - from| / (t_b - t_a), the peak rate of the profile.
TEST(ZmpReference, IsContinuousWithBoundedRate) {
  const FootstepPlan plan = walking_plan(7, 0.3, 0.25);
  const ZmpReference zmp(&plan);
  double v_max = 0.0;
  for (const Transfer& tr : transfers(plan))
    v_max = std::max(v_max, 15.0 / 8.0 * (tr.to - tr.from).norm() / (tr.t_b - tr.t_a));
  const double h = 1e-4;
  Eigen::Vector2d previous = zmp.at(0.0);
  double worst = 0.0;
  for (double t = h; t < plan.end_time() + 0.5; t += h) {
    const Eigen::Vector2d p = zmp.at(t);
    worst = std::max(worst, (p - previous).norm() / h);
    previous = p;
  }
  EXPECT_LE(worst, v_max * (1.0 + 1e-6));
  EXPECT_GT(worst, 0.9 * v_max);  // the bound is tight: the sampling does reach the peak rate
}

TEST(ZmpReference, SeesLandingChangesAndAppendedStepsAtOnce) {
  FootstepPlan plan = walking_plan(4, 0.2);
  const ZmpReference zmp(&plan);
  const double before = plan.step_start(2) - 0.01;  // double support after step 1
  const double during = plan.step_start(3) + 0.2;   // single support of step 3, on step 2's foot
  const Eigen::Vector2d p_before = zmp.at(before);
  Pose2 moved = plan[2].pose;
  moved.x += 0.05;
  moved.y -= 0.03;
  plan.set_landing(2, moved);
  EXPECT_EQ(zmp.at(before), p_before);  // step 2 has not landed by then
  EXPECT_EQ(zmp.at(during), xy(moved));

  const Eigen::Vector2d old_final = zmp.final_center();
  Footstep extra;
  extra.side = Side::Right;  // step 3 moved the left foot
  extra.pose = Pose2{1.0, -0.095, 0.0};
  plan.push_back(extra);
  EXPECT_NE(zmp.final_center(), old_final);
  EXPECT_EQ(zmp.at(plan.end_time() + 1.0),
            0.5 * (xy(plan[3].pose) + xy(extra.pose)));
}

TEST(ZmpReference, AnEmptyPlanStandsAtTheStartCentre) {
  const FootstepPlan plan(Pose2{0.1, 0.2, 0.0}, Pose2{0.3, -0.1, 0.0}, 0.5, 0.5);
  const ZmpReference zmp(&plan);
  const Eigen::Vector2d c0(0.2, 0.05);
  for (double t = 0.0; t < 3.0; t += 0.05) EXPECT_LT((zmp.at(t) - c0).norm(), 1e-15);
  EXPECT_LT((zmp.final_center() - c0).norm(), 1e-15);
}

TEST(ZmpReference, RejectsANullPlan) {
  try {
    const ZmpReference zmp(nullptr);
    ADD_FAILURE() << "a null plan was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "plan");
  }
}

// Each foot's ZMP point (in its sole frame, e.g. its sole polygon's centroid) moves the planned
// ZMP by R(yaw) z_side from the sole pose: single supports stand on it, the stances are the
// midpoints of the two feet's points; footstep poses themselves are unchanged.
TEST(ZmpReference, StandsOnEachFootsZmpPoint) {
  const FootstepPlan plan = walking_plan(5, 0.2, 0.3);
  ZmpPoints points;
  points.point[index(Side::Left)] = Eigen::Vector2d(0.032, 0.0075);
  points.point[index(Side::Right)] = Eigen::Vector2d(0.032, -0.0075);
  const ZmpReference plain(&plan), zmp(&plan, points);
  auto moved = [&](const Pose2& p, Side s) {
    const Eigen::Vector2d& z = points.point[index(s)];
    return Eigen::Vector2d(p.x + std::cos(p.yaw) * z.x() - std::sin(p.yaw) * z.y(),
                           p.y + std::sin(p.yaw) * z.x() + std::cos(p.yaw) * z.y());
  };
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const Side sup = other(plan[i].side);
    const Eigen::Vector2d expect = moved(plan.foot_before_step(i, sup), sup);
    EXPECT_LT((zmp.support_position(i) - expect).norm(), 1e-15);
    const double t_mid = plan.landing_time(i) - 0.5 * plan[i].single_support;
    EXPECT_LT((zmp.at(t_mid) - expect).norm(), 1e-15);
    EXPECT_GT((plain.at(t_mid) - expect).norm(), 0.03);
  }
  const Eigen::Vector2d c0 =
      0.5 * (moved(plan.start(Side::Left), Side::Left) + moved(plan.start(Side::Right), Side::Right));
  EXPECT_LT((zmp.start_center() - c0).norm(), 1e-15);
  EXPECT_LT((zmp.at(0.0) - c0).norm(), 1e-15);
  const std::size_t n = plan.size();
  const Eigen::Vector2d cf = 0.5 * (moved(plan.foot_before_step(n, Side::Left), Side::Left) +
                                    moved(plan.foot_before_step(n, Side::Right), Side::Right));
  EXPECT_LT((zmp.final_center() - cf).norm(), 1e-15);
  ZmpPoints bad;
  bad.point[0].x() = std::nan("");
  EXPECT_THROW(ZmpReference(&plan, bad), InvalidArgument);
}
