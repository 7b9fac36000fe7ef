// Whole-walk properties of the pipeline of Fig. 2, and the proof that a control cycle performs
// no heap allocation (a counting malloc/operator new interposed in this executable).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iterator>
#include <random>
#include <utility>
#include <vector>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/hrp2like.hpp"
#include "legmotion/pattern_generator.hpp"

namespace legmotion {
namespace {

PatternGenerator straight_walk(int steps, const GeneratorSettings& s = {}, double single_support = 0.7,
                               double double_support = 0.1, double initial_ds = 1.0, double final_ds = 1.0) {
  PatternGenerator g(testing::hrp2like_config(), s, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}, initial_ds,
                     final_ds);
  for (int i = 0; i < steps; ++i) {
    Footstep f;
    f.side = i % 2 == 0 ? Side::Right : Side::Left;
    f.pose = Pose2{0.2 * (i + 1), f.side == Side::Right ? -0.095 : 0.095, 0.0};
    f.single_support = single_support;
    f.double_support = double_support;
    g.add_footstep(f);
  }
  return g;
}

/// What check_run.py checks of the soles, recomputed from the cycle outputs of a whole walk.
struct SoleTruth {
  double slide = 0.0;           ///< largest motion of a standing sole from where it stood [m] (0.1 m x rad)
  double lowest_corner = 1e9;   ///< lowest sole corner over the walk [m]
  double landing_error = 0.0;   ///< largest xy distance at touch-down from the realized footprint [m]
  double landing_height = 0.0;  ///< largest |z| at touch-down [m]
  int touch_downs = 0;
  int support_mismatches = 0;   ///< single-support rows whose `support` is not the foot that stays down
  long cycles = 0;
};

SoleTruth run_and_check(PatternGenerator& g, long max_cycles = 100000) {
  SoleTruth t;
  const std::vector<Eigen::Vector2d> poly[2] = {g.model().config().sole_polygon_of(Side::Left),
                                                 g.model().config().sole_polygon_of(Side::Right)};
  bool anchored[2] = {false, false};
  Eigen::Isometry3d anchor[2];
  std::vector<std::pair<int, Eigen::Isometry3d>> landings;
  int prev_single = -1;
  auto visit = [&](const CycleOutput& o) {
    for (int s = 0; s < 2; ++s) {
      for (const auto& c : poly[s]) t.lowest_corner = std::min(t.lowest_corner, (o.sole[s] * Eigen::Vector3d(c.x(), c.y(), 0.0)).z());
      const Side side = s == 0 ? Side::Left : Side::Right;
      const bool standing = !o.phase.single() || other(g.plan()[o.phase.step].side) == side;
      if (!standing) {
        anchored[s] = false;
        continue;
      }
      if (!anchored[s]) {
        anchor[s] = o.sole[s];
        anchored[s] = true;
      }
      const Eigen::Isometry3d rel = anchor[s].inverse() * o.sole[s];
      t.slide = std::max({t.slide, rel.translation().norm(), 0.1 * Eigen::AngleAxisd(rel.linear()).angle()});
    }
    if (o.phase.single() && o.support != other(g.plan()[o.phase.step].side)) ++t.support_mismatches;
    if (prev_single >= 0 && !o.phase.single()) {
      landings.emplace_back(prev_single, o.sole[index(g.plan()[prev_single].side)]);
    }
    prev_single = o.phase.single() ? o.phase.step : -1;
  };
  visit(g.output());
  while (!g.finished() && t.cycles < max_cycles) {
    visit(g.step());
    ++t.cycles;
  }
  for (const auto& [i, T] : landings) {
    const Pose2& r = g.footprints()[i].realized;
    t.landing_error = std::max(t.landing_error, std::hypot(T.translation().x() - r.x, T.translation().y() - r.y));
    t.landing_height = std::max(t.landing_height, std::abs(T.translation().z()));
  }
  t.touch_downs = static_cast<int>(landings.size());
  return t;
}

TEST(PatternGenerator, CycleDoesNotAllocate) {
  PatternGenerator g = straight_walk(6);
  for (int k = 0; k < 20; ++k) g.step();  // first cycles may size solver workspaces
  long cycles = 0;
  int retimed = 0;
  testing::ScopedAllocationCount counting;
  while (!g.finished()) {
    if (cycles == 150) g.change_footstep(2, Pose2{0.62, -0.07, 0.1});  // an event mid-walk
    if (cycles == 160) g.change_timing(4, 0.8, 0.12);                   // a later step re-timed
    const CycleOutput& o = g.output();
    if (o.phase.single() && o.phase.step == 3 && o.t - g.plan().step_start(3) > 0.2 - 1e-9 &&
        o.t - g.plan().step_start(3) < 0.2 + 1e-9)  // the swinging step re-timed mid-swing
      retimed += g.change_remaining_swing(g.plan().landing_time(3) - o.t + 0.05) == ChangeStatus::Applied;
    g.step();
    ++cycles;
  }
  const testing::AllocationCount c = counting.stop();
  EXPECT_GT(cycles, 1000);
  EXPECT_EQ(retimed, 1);
  EXPECT_EQ(c.total(), 0) << "allocations over " << cycles << " cycles (" << c.new_calls << " operator new, "
                          << c.malloc_calls << " malloc)";
  EXPECT_TRUE(g.failure().empty()) << g.failure();
}

TEST(PatternGenerator, CounterSeesAllocations) {
  // The counter itself must be able to fail the test above.
  testing::ScopedAllocationCount counting;
  // volatile: the compiler may drop an unused new/delete or malloc/free pair (it did at -O1 under ASan).
  std::vector<double>* volatile v = new std::vector<double>(100);
  void* volatile p = std::malloc(64);
  const testing::AllocationCount c = counting.stop();
  std::free(p);
  delete v;
  EXPECT_GE(c.total(), 3);
}

TEST(PatternGenerator, StraightWalkInvariants) {
  PatternGenerator g = straight_walk(6);
  const RobotModel& m = g.model();
  double min_d = 1e9, max_ratio = 0.0;
  while (!g.finished()) {
    const CycleOutput& o = g.step();
    ASSERT_TRUE(o.q.allFinite());
    for (int j = 0; j < 12; ++j) {
      ASSERT_GE(o.q[j], m.lower_limits()[j] - 1e-9);
      ASSERT_LE(o.q[j], m.upper_limits()[j] + 1e-9);
      max_ratio = std::max(max_ratio, std::abs(o.qdot[j]) / m.velocity_limits()[j]);
    }
    min_d = std::min(min_d, o.min_distance);
  }
  EXPECT_TRUE(g.failure().empty()) << g.failure();
  EXPECT_EQ(g.steps_completed(), 6);
  EXPECT_GE(min_d, 0.03 - 1e-3);
  EXPECT_LE(max_ratio, 1.0 + 1e-9);
  for (const auto& f : g.footprints()) {
    EXPECT_TRUE(f.landed);
    EXPECT_NEAR(f.realized.x, f.given.x, 0.01);
  }
}

// The walk of issue 10: three side steps to the left, the second (right foot) dropped onto the
// left sole and moved by the overlap removal. The QP's fallback used to turn the held sole into a
// cost: the right sole slid 8.5 mm in double support and sank 7.6 mm. Fallbacks now keep the
// sole rows hard (leg_qp.hpp): standing soles stay put, no sole goes below the ground.
TEST(PatternGenerator, SideStepsWithOverlapKeepTheSolesOnTheGround) {
  PatternGenerator g(testing::hrp2like_config(), GeneratorSettings{}, Pose2{0.0, 0.095, 0.0},
                     Pose2{0.0, -0.095, 0.0}, 1.0, 1.0);
  const Pose2 landings[3] = {{0.0, 0.295, 0.0}, {0.0, 0.195, 0.0}, {0.0, 0.495, 0.0}};
  for (int i = 0; i < 3; ++i) {
    Footstep f;
    f.side = i % 2 == 0 ? Side::Left : Side::Right;
    f.pose = landings[i];
    g.add_footstep(f);
  }
  const SoleTruth t = run_and_check(g);
  EXPECT_TRUE(g.failure().empty()) << g.failure();
  EXPECT_EQ(g.steps_completed(), 3);
  EXPECT_TRUE(g.footprints()[1].by_overlap);
  EXPECT_LT(t.slide, 1e-4);
  EXPECT_GT(t.lowest_corner, -1e-4);
  EXPECT_LT(t.landing_error, 1e-3);
  EXPECT_LT(t.landing_height, 1e-4);
  EXPECT_EQ(t.support_mismatches, 0);
}

// Any control period in 0.002-0.01 s and durations that are no multiple of it: every step
// touches down on its footprint at z = 0, no standing sole slides, the walk completes.
TEST(PatternGenerator, TimelineForAnyPeriodAndDuration) {
  const double periods[] = {0.002, 0.003, 0.004, 0.005, 0.006, 0.007, 0.008, 0.009, 0.01};
  const double singles[] = {0.701, 0.7, 0.7333, 0.8049};
  for (std::size_t k = 0; k < std::size(periods); ++k) {
    GeneratorSettings s;
    s.control_period = periods[k];
    const double ss = singles[k % std::size(singles)];
    PatternGenerator g = straight_walk(4, s, ss, 0.1037, 0.9013, 0.7777);
    const SoleTruth t = run_and_check(g);
    SCOPED_TRACE("control_period " + std::to_string(periods[k]) + ", single_support " + std::to_string(ss));
    EXPECT_TRUE(g.failure().empty()) << g.failure();
    EXPECT_EQ(g.steps_completed(), 4);
    EXPECT_EQ(t.touch_downs, 4);
    EXPECT_LT(t.slide, 1e-4);
    EXPECT_GT(t.lowest_corner, -2e-4);  // the swing tracking lag (docs/pipeline.md): 0.15 mm at 10 ms
    EXPECT_LT(t.landing_error, 1e-3);
    EXPECT_LT(t.landing_height, 1e-4);
    EXPECT_EQ(t.support_mismatches, 0);
    // The walk lasts the used durations.
    EXPECT_NEAR(g.time(), g.plan().end_time(), 1e-9);
    EXPECT_NE(g.plan().timing(0).single_support.used, 0.0);
  }
}

// A single support too short for any leg: the walk ends, and never with steps missing and no
// reason.
TEST(PatternGenerator, UnreachableTimingEndsWithAFailure) {
  PatternGenerator g = straight_walk(2, GeneratorSettings{}, 1e-4, 0.1);
  EXPECT_EQ(g.plan().timing(0).single_support.periods, 1);
  run_and_check(g, 5000);
  ASSERT_TRUE(g.finished());
  EXPECT_LT(g.steps_completed(), 2);
  EXPECT_FALSE(g.failure().empty());
}

TEST(PatternGenerator, StartStanceCloserThanTheSafetyDistanceIsRefused) {
  GeneratorSettings s;
  s.safety_distance = 0.15;
  try {
    PatternGenerator g(testing::hrp2like_config(), s, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0});
    FAIL() << "accepted a stance that violates d_s";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "start");
  }
  s.collision_avoidance = false;  // the conventional generator does not promise d_s
  EXPECT_NO_THROW(PatternGenerator(testing::hrp2like_config(), s, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}));
}

// The 110-degree turn of wide_step_turning.yaml (and its mirror): with both hip yaws at their
// dampers in single support the hard problem has no solution for 17 cycles. With the yaw
// relaxation (WhenInfeasible) every cycle is solved (no fallback), the soles stay put and the
// waist stays within 1 degree of its yaw reference.
TEST(PatternGenerator, WideStepTurningWithYawRelaxation) {
  for (const double sign : {1.0, -1.0}) {
    const double deg = M_PI / 180.0;
    for (const WaistYawRelaxation mode : {WaistYawRelaxation::Off, WaistYawRelaxation::WhenInfeasible}) {
      GeneratorSettings s;
      s.soft_waist_height = true;
      s.waist_yaw_relaxation = mode;
      PatternGenerator g(testing::hrp2like_config(), s, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}, 1.0, 1.0);
      const Side first = sign > 0 ? Side::Left : Side::Right;
      const double yaws[3] = {55 * deg, 110 * deg, 110 * deg};
      for (int i = 0; i < 3; ++i) {
        Footstep f;
        f.side = i % 2 == 0 ? first : other(first);
        const double lateral = f.side == Side::Left ? 0.095 : -0.095;
        const double yaw = sign * yaws[i];
        f.pose = Pose2{-std::sin(yaw) * lateral, std::cos(yaw) * lateral, yaw};
        f.single_support = 0.8;
        f.step_height = 0.05;
        g.add_footstep(f);
      }
      int not_ok = 0;
      double yaw_dev = 0.0;
      while (!g.finished()) {
        const CycleOutput& o = g.step();
        not_ok += o.qp_status != QpStatus::Ok;
        const double yaw = std::atan2(o.waist.linear()(1, 0), o.waist.linear()(0, 0));
        yaw_dev = std::max(yaw_dev, std::abs(wrap_angle(yaw - o.waist_yaw_reference)));
      }
      SCOPED_TRACE(std::string(to_string(mode)) + (sign > 0 ? " left" : " right"));
      EXPECT_TRUE(g.failure().empty()) << g.failure();
      if (mode == WaistYawRelaxation::Off) {
        EXPECT_GT(not_ok, 0);  // the measured 17 fallback cycles
      } else {
        EXPECT_EQ(not_ok, 0);
        EXPECT_LT(yaw_dev, 1.0 * deg);
      }
    }
  }
}

// Random ill-placed walks (overlapping, crossed, turned, out-of-reach landings, changes at any
// cycle): whatever the solver falls back to, no standing sole slides and no sole goes below the
// ground, and a walk that ends early says why.
TEST(PatternGenerator, RandomIllPlacedWalksKeepTheSolesPut) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int completed = 0;
  for (int walk = 0; walk < 16; ++walk) {
    PatternGenerator g(testing::hrp2like_config(), GeneratorSettings{}, Pose2{0.0, 0.095, 0.0},
                       Pose2{0.0, -0.095, 0.0}, 0.4, 0.6);
    double x = 0.0;
    for (int i = 0; i < 5; ++i) {
      Footstep f;
      f.side = i % 2 == 0 ? Side::Right : Side::Left;
      x += -0.05 + 0.3 * u(rng);
      const double nominal = f.side == Side::Right ? -0.095 : 0.095;
      f.pose = Pose2{x, nominal + (-0.2 + 0.32 * u(rng)) * (nominal > 0 ? 1 : -1), -0.4 + 0.8 * u(rng)};
      f.single_support = 0.6 + 0.3 * u(rng);
      f.double_support = 0.05 + 0.1 * u(rng);
      f.step_height = 0.05;
      g.add_footstep(f);
    }
    const SoleTruth t = run_and_check(g);
    SCOPED_TRACE("walk " + std::to_string(walk));
    EXPECT_LT(t.slide, 1e-4);
    EXPECT_GT(t.lowest_corner, -1e-3);
    EXPECT_EQ(t.support_mismatches, 0);
    ASSERT_TRUE(g.finished());
    if (g.failure().empty()) {
      ++completed;
      EXPECT_EQ(g.steps_completed(), 5);
      EXPECT_LT(t.landing_error, 1e-3);
    }
  }
  EXPECT_GE(completed, 8);
}

}  // namespace
}  // namespace legmotion
