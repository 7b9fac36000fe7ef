#include "legmotion/cog/cog_generator.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "fixtures/allocation_counter.hpp"
#include "legmotion/common.hpp"

using namespace legmotion;
using legmotion::testing::AllocationCount;
using legmotion::testing::ScopedAllocationCount;

namespace {

constexpr double kComHeight = 0.81;
const Eigen::Vector3d kWaistOffset(0.02, -0.01, 0.12);

Eigen::Vector2d xy(const Pose2& p) { return Eigen::Vector2d(p.x, p.y); }

/// The straight walk: 0.2 m steps, 0.7 s single / 0.1 s double support, alternating
/// right/left from (0, +-0.095); the last step closes the stance.
FootstepPlan straight_walk(int n = 6, double final_double_support = 2.0) {
  FootstepPlan plan(Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}, 1.0, final_double_support);
  plan.reserve(16);
  for (int k = 0; k < n; ++k) {
    Footstep f;
    f.side = k % 2 == 0 ? Side::Right : Side::Left;
    const double x = k + 1 < n ? 0.2 * (k + 1) : 0.2 * k;
    f.pose = Pose2{x, f.side == Side::Left ? 0.095 : -0.095, 0.0};
    f.single_support = 0.7;
    f.double_support = 0.1;
    plan.push_back(f);
  }
  return plan;
}

/// Alternating steps turning by `turn` per step about the stance centre, starting at yaw0.
FootstepPlan turning_walk(int n, double yaw0, double turn, double stride) {
  auto foot = [](double cx, double cy, double yaw, double lateral) {
    return Pose2{cx - std::sin(yaw) * lateral, cy + std::cos(yaw) * lateral, yaw};
  };
  FootstepPlan plan(foot(0, 0, yaw0, 0.095), foot(0, 0, yaw0, -0.095), 1.0, 2.0);
  double cx = 0.0, cy = 0.0;
  for (int k = 0; k < n; ++k) {
    const double yaw = yaw0 + turn * (k + 1);
    cx += stride * std::cos(yaw);
    cy += stride * std::sin(yaw);
    Footstep f;
    f.side = k % 2 == 0 ? Side::Right : Side::Left;
    f.pose = foot(cx, cy, yaw, f.side == Side::Left ? 0.095 : -0.095);
    plan.push_back(f);
  }
  return plan;
}

CogGenerator make_generator(const FootstepPlan& plan, double waist_yaw = 0.0) {
  const ZmpReference zmp(&plan);
  const Eigen::Vector2d c0 = zmp.start_center();
  return CogGenerator(&plan, CogSettings{}, Eigen::Vector3d(c0.x(), c0.y(), kComHeight),
                      kWaistOffset, waist_yaw);
}

struct Sample {
  double t;
  CogState cog;
  WaistReference waist;
  Eigen::Vector2d jerk;
};

/// Runs to end_time() (+ extra); `event(gen)` is called before every update.
template <class Event>
std::vector<Sample> run(CogGenerator& gen, const FootstepPlan& plan, Event event,
                        double extra = 0.0) {
  std::vector<Sample> out;
  out.push_back({gen.time(), gen.state(), gen.waist(), Eigen::Vector2d::Zero()});
  while (gen.time() < plan.end_time() + extra - 1e-9) {
    event(gen);
    gen.update();
    out.push_back({gen.time(), gen.state(), gen.waist(), gen.preview_control().input()});
  }
  return out;
}
std::vector<Sample> run(CogGenerator& gen, const FootstepPlan& plan) {
  return run(gen, plan, [](CogGenerator&) {});
}

double zmp_error(const Sample& s) { return (s.cog.zmp_ref - s.cog.zmp_plan).norm(); }

}  // namespace

TEST(CogGenerator, StartsAtRestOverTheInitialCom) {
  const FootstepPlan plan = straight_walk();
  const Eigen::Vector3d com(0.01, -0.005, kComHeight);
  const CogGenerator gen(&plan, CogSettings{}, com, kWaistOffset, 0.3);
  EXPECT_EQ(gen.time(), 0.0);
  EXPECT_EQ(gen.state().position, com);
  EXPECT_EQ(gen.state().velocity, Eigen::Vector3d::Zero());
  EXPECT_EQ(gen.state().acceleration, Eigen::Vector3d::Zero());
  EXPECT_EQ(gen.state().zmp_ref, com.head<2>());
  EXPECT_EQ(gen.state().zmp_plan, Eigen::Vector2d::Zero());  // the start stance centre
  const Eigen::Vector3d waist = com + Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * kWaistOffset;
  EXPECT_LT((gen.waist().position - waist).norm(), 1e-15);
  EXPECT_EQ(gen.waist().velocity, Eigen::Vector3d::Zero());
  EXPECT_EQ(gen.waist().yaw, 0.3);
  EXPECT_EQ(gen.waist().yaw_rate, 0.0);
}

// The acceptance test. Bounds: |zmp_ref - zmp_plan| <= 1 cm outside the first and last
// 0.2 s; after the 2 s final double support |c'| < 1 mm/s and |c - final centre| < 5 mm.
TEST(CogGenerator, StraightWalkTracksThePlanAndEndsAtRest) {
  const FootstepPlan plan = straight_walk();
  CogGenerator gen = make_generator(plan);
  const std::vector<Sample> samples = run(gen, plan);
  const double a = kComHeight / 9.81;
  double worst = 0.0, worst_t = 0.0;
  for (const Sample& s : samples) {
    // zmp_ref is the cart-table ZMP of the generated COG, whose height is constant.
    EXPECT_LT((s.cog.zmp_ref - (s.cog.position - a * s.cog.acceleration).head<2>()).norm(), 1e-12);
    EXPECT_EQ(s.cog.position.z(), kComHeight);
    EXPECT_EQ(s.cog.velocity.z(), 0.0);
    EXPECT_EQ(s.cog.acceleration.z(), 0.0);
    EXPECT_LT((s.cog.zmp_plan - gen.zmp_reference().at(s.t)).norm(), 1e-15);
    if (s.t < 0.2 || s.t > plan.end_time() - 0.2) continue;
    if (zmp_error(s) > worst) {
      worst = zmp_error(s);
      worst_t = s.t;
    }
  }
  const Sample& last = samples.back();
  const double end_position_error =
      (last.cog.position.head<2>() - gen.zmp_reference().final_center()).norm();
  std::cout << "[ measured ] max |zmp_ref - zmp_plan| " << worst * 1e3 << " mm at t = " << worst_t
            << " s; end: |c - centre| " << end_position_error * 1e3 << " mm, |c'| "
            << last.cog.velocity.norm() * 1e3 << " mm/s\n";
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(end_position_error, 0.005);
  EXPECT_LT(last.cog.velocity.norm(), 0.001);
  EXPECT_NEAR(last.t, plan.end_time(), 1e-9);
}

// Consecutive outputs are one period of the cart-table apart: with the jerk u held over the period,
// (c_{k+1} - c_k) / dt - (c'_k + c'_{k+1}) / 2 = -u dt^2 / 12 exactly, and the same for c' and c''.
TEST(CogGenerator, ConsecutiveCyclesAreOnePeriodOfTheCartTable) {
  const FootstepPlan plan = straight_walk();
  CogGenerator gen = make_generator(plan);
  const std::vector<Sample> samples = run(gen, plan);
  const double dt = 0.005;
  for (std::size_t k = 1; k < samples.size(); ++k) {
    const CogState& p = samples[k - 1].cog;
    const CogState& q = samples[k].cog;
    const Eigen::Vector2d u = samples[k].jerk;
    const Eigen::Vector2d dc = (q.position - p.position).head<2>() / dt -
                               0.5 * (p.velocity + q.velocity).head<2>();
    ASSERT_LT((dc + u * dt * dt / 12.0).norm(), 1e-9) << samples[k].t;
    const Eigen::Vector2d dv = (q.velocity - p.velocity).head<2>() / dt -
                               0.5 * (p.acceleration + q.acceleration).head<2>();
    ASSERT_LT(dv.norm(), 1e-9) << samples[k].t;
    ASSERT_LT(((q.acceleration - p.acceleration).head<2>() / dt - u).norm(), 1e-6) << samples[k].t;
  }
}

// A landing moved 5 cm in the middle of its swing. Bounds: the per-cycle change of the COG position
// and velocity at the event is at most the largest per-cycle change of the ordinary cycles of the
// same run; the ZMP error is back under 1 cm 0.3 s after the event and stays there.
TEST(CogGenerator, MovedFootstepMidSwingIsAbsorbedWithoutAJump) {
  FootstepPlan plan = straight_walk();
  CogGenerator gen = make_generator(plan);
  const std::size_t step = 3;
  const double t_event = plan.step_start(step) + 0.5 * plan[step].single_support;
  long event_cycle = -1;
  const std::vector<Sample> samples = run(gen, plan, [&](CogGenerator& g) {
    if (event_cycle < 0 && g.time() >= t_event) {
      Pose2 moved = plan[step].pose;
      moved.y += 0.05;  // outwards: step 3 is a left step
      plan.set_landing(step, moved);
      g.notify_plan_changed();
      event_cycle = g.cycle();
    }
  });
  ASSERT_GE(event_cycle, 0);
  // samples[k] is the state after update k; the event acts on update event_cycle.
  const std::size_t ev = static_cast<std::size_t>(event_cycle) + 1;
  auto change = [&](std::size_t k, int what) {
    const CogState& p = samples[k - 1].cog;
    const CogState& q = samples[k].cog;
    if (what == 0) return (q.position - p.position).norm();
    if (what == 1) return (q.velocity - p.velocity).norm();
    return (q.acceleration - p.acceleration).norm();
  };
  double ordinary[3] = {0, 0, 0};
  for (std::size_t k = 1; k < samples.size(); ++k)
    if (k != ev)
      for (int w = 0; w < 3; ++w) ordinary[w] = std::max(ordinary[w], change(k, w));
  double last_over = t_event;
  for (const Sample& s : samples)
    if (s.t > t_event && s.t < plan.end_time() - 0.2 && zmp_error(s) > 0.01) last_over = s.t;
  std::cout << "[ measured ] at the event: |dc| " << change(ev, 0) * 1e3 << " mm (ordinary max "
            << ordinary[0] * 1e3 << "), |dc'| " << change(ev, 1) * 1e3 << " mm/s (ordinary max "
            << ordinary[1] * 1e3 << "), |dc''| " << change(ev, 2) << " m/s^2 (ordinary max "
            << ordinary[2] << "); ZMP error over 1 cm until " << last_over - t_event
            << " s after the event\n";
  EXPECT_LE(change(ev, 0), ordinary[0]);
  EXPECT_LE(change(ev, 1), ordinary[1]);
  EXPECT_LT(last_over - t_event, 0.3);
  // The plan, and so the ZMP, follows the moved footstep; the walk still ends at rest.
  const double t_on_moved = plan.step_start(step + 1) + 0.3;
  const auto on_moved = std::find_if(samples.begin(), samples.end(),
                                     [&](const Sample& s) { return s.t >= t_on_moved; });
  EXPECT_LT((on_moved->cog.zmp_plan - xy(plan[step].pose)).norm(), 1e-12);
  EXPECT_LT(samples.back().cog.velocity.norm(), 0.001);
  EXPECT_LT((samples.back().cog.position.head<2>() - gen.zmp_reference().final_center()).norm(),
            0.005);
}

// The window is exactly the plan sampled at k dt .. (k + N) dt, whether it was shifted in or
// refreshed; refreshing an unchanged plan every cycle changes nothing, bit for bit.
TEST(CogGenerator, WindowIsThePlanSampledAhead) {
  const FootstepPlan plan = straight_walk();
  CogGenerator shifted = make_generator(plan);
  CogGenerator refreshed = make_generator(plan);
  const int N = shifted.preview_control().preview_length();
  while (shifted.time() < plan.end_time()) {
    shifted.update();
    refreshed.notify_plan_changed();
    refreshed.update();
    ASSERT_EQ(shifted.state().position, refreshed.state().position);
    ASSERT_EQ(shifted.state().zmp_ref, refreshed.state().zmp_ref);
    if (shifted.cycle() % 97 == 0) {
      for (int j = 0; j <= N; ++j)
        ASSERT_EQ(shifted.preview_control().reference(j),
                  shifted.zmp_reference().at((shifted.cycle() + j) * 0.005)) << j;
    }
  }
}

// Waist = COG + R_z(yaw) o, with the velocity of that expression; the yaw is the angular mean of
// the soles at every landing, constant in double support, and continuous through +-180 deg.
// Velocity check: position difference against the trapezoid of consecutive velocities. The COG
// part differs by exactly -u dt^2/12 (removed below); the rotating offset by about
// |o| |d^3 yaw/dt^3| dt^2/12 <= 0.124 * 61 * 2.5e-5 / 12 = 1.6e-5 m/s (peak third derivative
// 60 * 0.35 / 0.7^3 of a 0.35 rad minimum-jerk turn); a missing yaw-rate term would be off by
// |o| yaw_rate, up to 0.12 m/s.
TEST(CogGenerator, WaistTurnsWithTheMeanSoleYaw) {
  for (const double yaw0 : {0.0, 170.0 * M_PI / 180.0}) {
    const FootstepPlan plan = turning_walk(6, yaw0, 0.35, 0.15);
    CogGenerator gen = make_generator(plan, yaw0);
    const std::vector<Sample> samples = run(gen, plan);
    const double dt = 0.005;
    double max_step = 0.0;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const Sample& s = samples[k];
      const Eigen::Vector3d expected =
          s.cog.position + Eigen::AngleAxisd(s.waist.yaw, Eigen::Vector3d::UnitZ()) * kWaistOffset;
      ASSERT_LT((s.waist.position - expected).norm(), 1e-14);
      const PhaseInfo ph = plan.phase_at(s.t);
      if (!ph.single()) {
        const double mean_before = [&] {
          if (ph.kind == PhaseInfo::Kind::InitialDouble) return yaw0;
          const std::size_t n = static_cast<std::size_t>(ph.step) + 1;
          const double l = plan.foot_before_step(n, Side::Left).yaw;
          const double r = plan.foot_before_step(n, Side::Right).yaw;
          return l + 0.5 * wrap_angle(r - l);
        }();
        ASSERT_LT(std::abs(wrap_angle(s.waist.yaw - mean_before)), 1e-12) << s.t;
        ASSERT_EQ(s.waist.yaw_rate, 0.0) << s.t;
      }
      if (k == 0) continue;
      const Sample& p = samples[k - 1];
      max_step = std::max(max_step, std::abs(s.waist.yaw - p.waist.yaw));
      Eigen::Vector3d fd = (s.waist.position - p.waist.position) / dt;
      fd.head<2>() += s.jerk * dt * dt / 12.0;
      ASSERT_LT((fd - 0.5 * (s.waist.velocity + p.waist.velocity)).norm(), 3e-5) << s.t;
      ASSERT_LT(std::abs((s.waist.yaw - p.waist.yaw) / dt -
                         0.5 * (s.waist.yaw_rate + p.waist.yaw_rate)),
                1e-3)
          << s.t;
    }
    EXPECT_LT(max_step, 0.35 * 1.875 / 0.7 * dt * 1.01);  // peak rate of a 0.35 rad min-jerk move
    // Unwrapped: the mean of the last two soles, 5.5 turns on from yaw0 (past 180 deg for 170 deg).
    EXPECT_NEAR(samples.back().waist.yaw, yaw0 + 5.5 * 0.35, 1e-12);
  }
}

// A landing yaw changed in the middle of the swing re-targets the waist yaw: no jump in yaw or
// yaw rate (per-cycle changes at the event within the ordinary ones), and the new mean at landing.
TEST(CogGenerator, WaistYawFollowsALandingYawChange) {
  FootstepPlan plan = turning_walk(4, 0.0, 0.2, 0.15);
  CogGenerator gen = make_generator(plan);
  const std::size_t step = 2;
  const double t_event = plan.step_start(step) + 0.3;
  long event_cycle = -1;
  const std::vector<Sample> samples = run(gen, plan, [&](CogGenerator& g) {
    if (event_cycle < 0 && g.time() >= t_event) {
      Pose2 moved = plan[step].pose;
      moved.yaw += 0.25;
      plan.set_landing(step, moved);
      g.notify_plan_changed();
      event_cycle = g.cycle();
    }
  });
  const std::size_t ev = static_cast<std::size_t>(event_cycle) + 1;
  double ordinary_yaw = 0.0, ordinary_rate = 0.0;
  for (std::size_t k = 1; k < samples.size(); ++k) {
    if (k == ev) continue;
    ordinary_yaw = std::max(ordinary_yaw, std::abs(samples[k].waist.yaw - samples[k - 1].waist.yaw));
    ordinary_rate = std::max(ordinary_rate,
                             std::abs(samples[k].waist.yaw_rate - samples[k - 1].waist.yaw_rate));
  }
  EXPECT_LE(std::abs(samples[ev].waist.yaw - samples[ev - 1].waist.yaw), ordinary_yaw);
  EXPECT_LE(std::abs(samples[ev].waist.yaw_rate - samples[ev - 1].waist.yaw_rate), ordinary_rate);
  const double t_land = plan.landing_time(step);
  const auto landed = std::find_if(samples.begin(), samples.end(),
                                   [&](const Sample& s) { return s.t >= t_land; });
  const double support = plan.foot_before_step(step, other(plan[step].side)).yaw;
  const double mean = support + 0.5 * wrap_angle(plan[step].pose.yaw - support);
  EXPECT_LT(std::abs(wrap_angle(landed->waist.yaw - mean)), 1e-12);
  EXPECT_EQ(landed->waist.yaw_rate, 0.0);
}

TEST(CogGenerator, AnEmptyPlanStandsStill) {
  const FootstepPlan plan(Pose2{0.0, 0.1, 0.0}, Pose2{0.0, -0.1, 0.0}, 0.5, 0.5);
  CogGenerator gen = make_generator(plan);
  const std::vector<Sample> samples = run(gen, plan, [](CogGenerator&) {}, 2.0);
  for (const Sample& s : samples) {
    ASSERT_LT(s.cog.position.head<2>().norm(), 1e-12);
    ASSERT_LT(s.cog.velocity.norm(), 1e-12);
    ASSERT_LT(zmp_error(s), 1e-12);
  }
}

TEST(CogGenerator, BadInputsNameTheField) {
  const FootstepPlan plan = straight_walk();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d com(0.0, 0.0, kComHeight);
  auto field_of = [](auto&& make) -> std::string {
    try {
      make();
    } catch (const InvalidArgument& e) {
      return e.field();
    }
    return "(accepted)";
  };
  EXPECT_EQ(field_of([&] { CogGenerator(nullptr, CogSettings{}, com, kWaistOffset, 0.0); }), "plan");
  EXPECT_EQ(field_of([&] {
              CogGenerator(&plan, CogSettings{}, Eigen::Vector3d(nan, 0, kComHeight), kWaistOffset, 0.0);
            }),
            "initial_com");
  EXPECT_EQ(field_of([&] {
              CogGenerator(&plan, CogSettings{}, com, Eigen::Vector3d(0, nan, 0), 0.0);
            }),
            "waist_offset");
  EXPECT_EQ(field_of([&] { CogGenerator(&plan, CogSettings{}, com, kWaistOffset, nan); }),
            "initial_waist_yaw");
  EXPECT_EQ(field_of([&] {
              CogGenerator(&plan, CogSettings{}, Eigen::Vector3d(0, 0, 0.7), kWaistOffset, 0.0);
            }),
            "initial_com.z");
  CogSettings bad;
  bad.control_period = -0.005;
  EXPECT_EQ(field_of([&] { CogGenerator(&plan, bad, com, kWaistOffset, 0.0); }), "control_period");
  bad = CogSettings{};
  bad.preview_horizon = 0.001;
  EXPECT_EQ(field_of([&] { CogGenerator(&plan, bad, com, kWaistOffset, 0.0); }), "preview_horizon");
  // The plan itself refuses bad timing and positions before they reach the generator.
  FootstepPlan p(Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}, 1.0, 1.0);
  Footstep f;
  f.single_support = 0.0;
  EXPECT_EQ(field_of([&] { p.push_back(f); }), "footsteps[0].single_support");
  f.single_support = 0.7;
  f.double_support = -0.1;
  EXPECT_EQ(field_of([&] { p.push_back(f); }), "footsteps[0].double_support");
  f.double_support = 0.1;
  f.pose.y = nan;
  EXPECT_EQ(field_of([&] { p.push_back(f); }), "footsteps[0].y");
  EXPECT_EQ(field_of([&] { FootstepPlan(Pose2{nan, 0, 0}, Pose2{}, 1.0, 1.0); }), "start.left.x");
  EXPECT_EQ(field_of([&] { FootstepPlan(Pose2{}, Pose2{}, 0.0, 1.0); }), "initial_double_support");
}

TEST(CogGenerator, UpdateAndNotifyDoNotAllocate) {
  FootstepPlan plan = straight_walk();
  CogGenerator gen = make_generator(plan);
  {
    // The counter sees allocations: two new calls for the vector and its buffer, one for the
    // VectorXd object, whose coefficients Eigen takes from malloc.
    ScopedAllocationCount counting;
    std::vector<double>* v = new std::vector<double>(10);
    Eigen::VectorXd* e = new Eigen::VectorXd(10);
    const AllocationCount c = counting.stop();
    delete v;
    delete e;
    ASSERT_GE(c.total(), 4);  // (under ASan the sanitizer's hook counts all four as malloc calls)
  }
  long worst = 0;
  Footstep extra;
  extra.side = Side::Right;
  extra.pose = Pose2{1.2, -0.095, 0.0};
  while (gen.time() < plan.end_time()) {
    const bool change = gen.cycle() % 50 == 25;
    if (change) {
      Pose2 moved = plan[4].pose;
      moved.y += 0.001;
      plan.set_landing(4, moved);  // outside the counted region: the plan is the caller's
    }
    if (gen.cycle() == 700) plan.push_back(extra);  // reserved: no reallocation either
    ScopedAllocationCount counting;
    if (change || gen.cycle() == 700) gen.notify_plan_changed();
    gen.update();
    worst = std::max(worst, counting.stop().total());
  }
  EXPECT_EQ(worst, 0);
}
