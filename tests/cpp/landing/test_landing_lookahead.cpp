// The landing look-ahead (issue 13) over whole walks: it changes nothing where every landing is
// reachable, it adopts early what landing modification B would do late on crossed walks, its
// cycles allocate nothing, and its flags and latencies are reported in every cycle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/hrp2like.hpp"
#include "legmotion/pattern_generator.hpp"

namespace legmotion {
namespace {

struct Step {
  Side side;
  double x, y;
};

PatternGenerator walk(const std::vector<Step>& steps, const GeneratorSettings& s, double single_support) {
  PatternGenerator g(testing::hrp2like_config(), s, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}, 1.0, 1.0);
  for (const Step& st : steps) {
    Footstep f;
    f.side = st.side;
    f.pose = Pose2{st.x, st.y, 0.0};
    f.single_support = single_support;
    f.double_support = 0.1;
    g.add_footstep(f);
  }
  return g;
}

// scenarios/deeply_cross_legged_far.yaml
const std::vector<Step> kFar = {{Side::Left, 0.30, 0.03},
                                {Side::Right, 0.60, 0.07},
                                {Side::Left, 0.90, -0.02},
                                {Side::Right, 1.20, -0.10},
                                {Side::Left, 1.20, 0.09}};
// scenarios/deeply_cross_legged.yaml (0.9 s single support): late correction alone keeps it balanced
const std::vector<Step> kDeep = {{Side::Left, 0.30, 0.03},
                                 {Side::Right, 0.60, 0.03},
                                 {Side::Left, 0.90, 0.045},
                                 {Side::Right, 1.20, -0.10},
                                 {Side::Left, 1.20, 0.09}};
const std::vector<Step> kStraight = {{Side::Right, 0.2, -0.095}, {Side::Left, 0.4, 0.095},
                                     {Side::Right, 0.6, -0.095}, {Side::Left, 0.8, 0.095},
                                     {Side::Right, 0.8, -0.095}};

GeneratorSettings with_prediction(bool on) {
  GeneratorSettings s;
  s.landing_prediction = on;
  s.checks = false;
  return s;
}

TEST(LandingLookahead, ReachableWalkIsUnchanged) {
  // Every landing reachable: the shadow ends where it started, nothing is adopted, and the walk
  // is the same, cycle by cycle, as without prediction.
  PatternGenerator on = walk(kStraight, with_prediction(true), 0.7);
  PatternGenerator off = walk(kStraight, with_prediction(false), 0.7);
  int shadow_cycles = 0, adopted = 0;
  double dq = 0.0;
  while (!on.finished() && !off.finished()) {
    const CycleOutput& a = on.step();
    const CycleOutput& b = off.step();
    shadow_cycles += a.lookahead.shadow_cycles;
    adopted += a.lookahead.adopted ? 1 : 0;
    dq = std::max(dq, (a.q - b.q).cwiseAbs().maxCoeff());
    EXPECT_FALSE(a.lookahead.non_contracting);
  }
  EXPECT_TRUE(on.finished() && off.finished());
  EXPECT_GT(shadow_cycles, 1000);  // a look-ahead ran at every swing start
  EXPECT_EQ(adopted, 0);
  EXPECT_EQ(dq, 0.0);
  for (const RealizedFootstep& f : on.footprints()) EXPECT_FALSE(f.by_prediction);
}

TEST(LandingLookahead, FarCrossedLandingsAreAdoptedEarlyWithoutAllocating) {
  GeneratorSettings s = with_prediction(true);
  PatternGenerator g = walk(kFar, s, 0.8);
  for (int k = 0; k < 20; ++k) g.step();  // first cycles may size solver workspaces
  const double budget = s.lookahead_cycles_per_step;
  long cycles = 0, lookahead_cycles = 0, max_latency = 0;
  int adoptions = 0, finished_jobs = 0;
  double late_reach = 0.0;  // landing moved by B in the last 0.15 s before a touch-down [m]
  testing::ScopedAllocationCount counting;
  while (!g.finished()) {
    if (cycles == 700) g.change_footstep(3, Pose2{1.22, -0.11, 0.0});  // an event mid-walk
    const CycleOutput& o = g.step();
    ++cycles;
    if (o.lookahead.shadow_cycles > 0) ++lookahead_cycles;
    EXPECT_LE(o.lookahead.shadow_cycles, budget);
    if (o.lookahead.adopted) {
      ++adoptions;
      max_latency = std::max(max_latency, o.lookahead.latency);
    }
    if (o.lookahead.finished) ++finished_jobs;
  }
  const testing::AllocationCount c = counting.stop();
  EXPECT_EQ(c.total(), 0) << "allocations over " << cycles << " cycles, " << lookahead_cycles
                          << " of them with a look-ahead";
  EXPECT_TRUE(g.failure().empty()) << g.failure();
  EXPECT_GT(lookahead_cycles, 10);
  EXPECT_GE(adoptions, 2);
  EXPECT_GE(finished_jobs, 5);
  // A job is at most 3 runs of at most (1.0 + 0.8 + 0.1 + 0.8) / 0.005 cycles of the shadow.
  EXPECT_LE(max_latency, 3 * static_cast<long>(std::ceil(540.0 / budget)) + 1);
  for (const LandingChange& ch : g.landing_changes().entries())
    if (ch.cause == LandingCause::Reach && ch.t_last > ch.touch_down - 0.15)
      late_reach = std::max(late_reach, std::hypot(ch.to.x - ch.from.x, ch.to.y - ch.from.y));
  // The crossed landings were moved inward ahead (at the swing start of step 1, when the
  // shadow's late correction of step 2 took its ZMP out of the support polygon); what B still
  // does at the end is 2.3 cm (without prediction 15 cm: OffIsThePapersLateCorrection).
  EXPECT_LT(late_reach, 0.03);
  const auto& fp = g.footprints();
  EXPECT_TRUE(fp[1].by_prediction && fp[1].by_reach);
  EXPECT_LT(fp[1].realized.y, 0.03);   // the right sole no longer crosses the left sole's centre line
  EXPECT_GT(fp[2].realized.y, fp[1].realized.y);  // nor the left sole the right one's
  for (const RealizedFootstep& f : fp) {
    if (f.by_prediction) EXPECT_TRUE(f.by_reach);
    EXPECT_TRUE(f.landed);
  }
}

TEST(LandingLookahead, LateCorrectionThatKeepsTheBalanceIsLeftAlone) {
  // Issue 13 item 3b: on the deeply crossed walk B alone moves the crossed landings by 2.8 and
  // 6.5 cm in the final approach, and the walk stays balanced. The shadow's first run is that
  // walk; its cart-table ZMP stays inside the support polygon, so every job ends balanced and
  // the realized landings are those without prediction (within 1 cm asked; here identical).
  PatternGenerator on = walk(kDeep, with_prediction(true), 0.9);
  PatternGenerator off = walk(kDeep, with_prediction(false), 0.9);
  int balanced = 0, adopted = 0;
  double worst_outside = -1.0;
  while (!on.finished()) {
    const CycleOutput& o = on.step();
    if (o.lookahead.finished && o.lookahead.balanced) ++balanced;
    if (o.lookahead.adopted) ++adopted;
    if (o.lookahead.runs_completed > 0) worst_outside = std::max(worst_outside, o.lookahead.zmp_outside);
  }
  while (!off.finished()) off.step();
  ASSERT_TRUE(on.failure().empty()) << on.failure();
  ASSERT_TRUE(off.failure().empty()) << off.failure();
  EXPECT_GE(balanced, 5);
  EXPECT_EQ(adopted, 0);
  EXPECT_LT(worst_outside, 0.0);
  const auto& a = on.footprints();
  const auto& b = off.footprints();
  ASSERT_EQ(a.size(), b.size());
  double late_move = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LT(std::hypot(a[i].realized.x - b[i].realized.x, a[i].realized.y - b[i].realized.y), 0.01) << i;
    EXPECT_FALSE(a[i].by_prediction);
    late_move = std::max(late_move, std::hypot(a[i].realized.x - a[i].given.x, a[i].realized.y - a[i].given.y));
  }
  EXPECT_GT(late_move, 0.03);  // B did move the crossed landings (the walk is not a reachable one)
  // Forced adoption (the behaviour before the trigger) pulls the crossings back by centimetres.
  GeneratorSettings always = with_prediction(true);
  always.lookahead_adopt_always = true;
  PatternGenerator forced = walk(kDeep, always, 0.9);
  while (!forced.finished()) forced.step();
  double moved = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    moved = std::max(moved, std::hypot(forced.footprints()[i].realized.x - b[i].realized.x,
                                       forced.footprints()[i].realized.y - b[i].realized.y));
  EXPECT_GT(moved, 0.01);
}

TEST(LandingLookahead, OffIsThePapersLateCorrection) {
  PatternGenerator g = walk(kFar, with_prediction(false), 0.8);
  double late_reach = 0.0;
  while (!g.finished()) {
    const CycleOutput& o = g.step();
    EXPECT_EQ(o.lookahead.shadow_cycles, 0);
    EXPECT_EQ(o.time_us.lookahead, 0.0);
  }
  for (const LandingChange& ch : g.landing_changes().entries())
    if (ch.cause == LandingCause::Reach && ch.t_last > ch.touch_down - 0.15)
      late_reach = std::max(late_reach, std::hypot(ch.to.x - ch.from.x, ch.to.y - ch.from.y));
  EXPECT_GT(late_reach, 0.05);  // B alone moves the crossed landings by centimetres, late
  for (const RealizedFootstep& f : g.footprints()) EXPECT_FALSE(f.by_prediction);
}

TEST(LandingLookahead, SettingsAreValidated) {
  GeneratorSettings s;
  s.lookahead_max_runs = 4;
  EXPECT_THROW(s.validate(), InvalidArgument);
  s = GeneratorSettings{};
  s.lookahead_cycles_per_step = 0;
  EXPECT_THROW(s.validate(), InvalidArgument);
  s = GeneratorSettings{};
  s.lookahead_steps = 3;
  EXPECT_THROW(s.validate(), InvalidArgument);
  s = GeneratorSettings{};
  s.lookahead_tolerance = 0.0;
  EXPECT_THROW(s.validate(), InvalidArgument);
  s = GeneratorSettings{};
  s.lookahead_zmp_trigger = 0.2;
  EXPECT_THROW(s.validate(), InvalidArgument);
  s = GeneratorSettings{};
  s.swing_velocity_step = -0.1;
  EXPECT_THROW(s.validate(), InvalidArgument);
}

}  // namespace
}  // namespace legmotion
