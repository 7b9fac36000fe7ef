// The timeline of the footstep plan: durations rounded to whole control periods, every phase
// boundary a cycle time k * dt, requested vs used durations reported.
#include "legmotion/footstep_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace legmotion {
namespace {

Footstep step(Side side, double x, double ss, double ds) {
  Footstep f;
  f.side = side;
  f.pose = Pose2{x, side == Side::Left ? 0.095 : -0.095, 0.0};
  f.single_support = ss;
  f.double_support = ds;
  return f;
}

TEST(FootstepPlan, DurationsAreRoundedToWholePeriods) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> period(0.002, 0.01), duration(1e-4, 1.2);
  for (int trial = 0; trial < 200; ++trial) {
    const double dt = period(rng);
    const double ids = duration(rng), fds = duration(rng);
    FootstepPlan plan(Pose2{0, 0.095, 0}, Pose2{0, -0.095, 0}, ids, fds, dt);
    for (int i = 0; i < 5; ++i)
      plan.push_back(step(i % 2 == 0 ? Side::Right : Side::Left, 0.2 * i, duration(rng), duration(rng)));
    auto check = [&](const RoundedDuration& r, double requested) {
      EXPECT_EQ(r.requested, requested);
      EXPECT_GE(r.periods, 1);
      EXPECT_EQ(r.used, static_cast<double>(r.periods) * dt);
      // Nearest whole number of periods, at least one.
      EXPECT_LE(std::abs(r.used - requested), (r.periods == 1 ? 1.0 : 0.5) * dt * (1 + 1e-9));
    };
    check(plan.initial_timing(), ids);
    check(plan.final_timing(), fds);
    long k = plan.initial_timing().periods;
    for (std::size_t i = 0; i < plan.size(); ++i) {
      const StepTiming& tm = plan.timing(i);
      EXPECT_EQ(plan[i].single_support, tm.single_support.used);
      EXPECT_EQ(plan[i].double_support, tm.double_support.used);
      // Boundaries are exactly the cycle times k * dt of the generator's clock.
      EXPECT_EQ(plan.step_start(i), static_cast<double>(k) * dt);
      k += tm.single_support.periods;
      EXPECT_EQ(plan.landing_time(i), static_cast<double>(k) * dt);
      k += tm.double_support.periods;
    }
    k += plan.final_timing().periods;
    EXPECT_EQ(plan.end_time(), static_cast<double>(k) * dt);
    // Sampled at mid-cycle, every cycle falls in exactly one phase, single supports in order.
    int last_single = -1;
    for (long c = 0; c < k; ++c) {
      const PhaseInfo ph = plan.phase_at((static_cast<double>(c) + 0.5) * dt);
      if (ph.single()) {
        EXPECT_GE(ph.step, last_single);
        EXPECT_LE(ph.step, last_single + 1);
        last_single = ph.step;
        EXPECT_LE(ph.t_start, c * dt + 1e-12);
        EXPECT_GE(ph.t_end, (c + 1) * dt - 1e-12);
      }
    }
    EXPECT_EQ(last_single, 4);
  }
}

TEST(FootstepPlan, ShortDurationsTakeOnePeriod) {
  FootstepPlan plan(Pose2{0, 0.095, 0}, Pose2{0, -0.095, 0}, 1e-4, 0.7011, 0.005);
  plan.push_back(step(Side::Right, 0.1, 1e-4, 0.0026));
  EXPECT_EQ(plan.initial_timing().periods, 1);
  EXPECT_EQ(plan.timing(0).single_support.used, 0.005);
  EXPECT_TRUE(plan.timing(0).single_support.rounded());
  EXPECT_EQ(plan.timing(0).double_support.periods, 1);
  EXPECT_EQ(plan.final_timing().periods, 140);
  EXPECT_EQ(plan.final_timing().used, 140 * 0.005);
}

TEST(FootstepPlan, WithoutAPeriodDurationsAreKept) {
  FootstepPlan plan(Pose2{0, 0.095, 0}, Pose2{0, -0.095, 0}, 1.0, 1.0);
  plan.push_back(step(Side::Right, 0.1, 0.701, 0.1));
  EXPECT_FALSE(plan.timing(0).single_support.rounded());
  EXPECT_DOUBLE_EQ(plan.landing_time(0), 1.701);
  EXPECT_DOUBLE_EQ(plan.end_time(), 2.801);
  EXPECT_THROW(FootstepPlan(Pose2{}, Pose2{}, 1.0, 1.0, -0.005), InvalidArgument);
}

TEST(FootstepPlan, RetimingMovesTheLaterSteps) {
  FootstepPlan p(Pose2{0, 0.1, 0}, Pose2{0, -0.1, 0}, 0.5, 0.7, 0.005);
  for (int i = 0; i < 4; ++i) {
    Footstep f;
    f.side = i % 2 == 0 ? Side::Right : Side::Left;
    f.pose = Pose2{0.2 * (i + 1), f.side == Side::Right ? -0.1 : 0.1, 0};
    f.single_support = 0.7;
    f.double_support = 0.1;
    p.push_back(f);
  }
  const double start1 = p.step_start(1), land3 = p.landing_time(3), end = p.end_time();
  p.set_timing(1, 0.9013, 0.2);  // + 0.2 s single (0.9 s used), + 0.1 s double
  EXPECT_DOUBLE_EQ(p.step_start(1), start1);
  EXPECT_DOUBLE_EQ(p.timing(1).single_support.requested, 0.9013);
  EXPECT_EQ(p.timing(1).single_support.periods, 180);
  EXPECT_DOUBLE_EQ(p.landing_time(1), 180 * 0.005 + p.step_start(1));
  EXPECT_NEAR(p.landing_time(3), land3 + 0.3, 1e-12);
  EXPECT_NEAR(p.end_time(), end + 0.3, 1e-12);
  // Every boundary stays a whole number of periods.
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_NEAR(p.step_start(i) / 0.005, std::round(p.step_start(i) / 0.005), 1e-9);
    EXPECT_NEAR(p.landing_time(i) / 0.005, std::round(p.landing_time(i) / 0.005), 1e-9);
  }
  EXPECT_EQ(p.phase_at(p.landing_time(1) - 0.001).kind, PhaseInfo::Kind::Single);
  EXPECT_EQ(p.phase_at(p.landing_time(1) + 0.15).kind, PhaseInfo::Kind::Double);
  EXPECT_THROW(p.set_timing(1, 0.0, 0.1), InvalidArgument);
  EXPECT_THROW(p.set_timing(9, 0.7, 0.1), InvalidArgument);
}

}  // namespace
}  // namespace legmotion
