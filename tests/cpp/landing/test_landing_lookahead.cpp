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
  // The crossed landings were moved inward a swing ahead; what B still does at the end is small.
  EXPECT_LT(late_reach, 0.01);
  const auto& fp = g.footprints();
  EXPECT_TRUE(fp[1].by_prediction && fp[1].by_reach);
  EXPECT_LT(fp[1].realized.y, 0.03);   // the right sole no longer crosses the left sole's centre line
  EXPECT_GT(fp[2].realized.y, fp[1].realized.y);  // nor the left sole the right one's
  for (const RealizedFootstep& f : fp) {
    if (f.by_prediction) EXPECT_TRUE(f.by_reach);
    EXPECT_TRUE(f.landed);
  }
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
}

}  // namespace
}  // namespace legmotion
