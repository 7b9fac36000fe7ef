// The stepper (push recovery by stepping) on the kinematic generator: a DCM error fed during a
// swing moves the landing by e exp(omega T) within the bounds; toward the standing leg it crosses
// the legs when allowed (outside the stance sole's forbidden region) and never when forbidden;
// without an error nothing changes; a cycle with the stepper does not allocate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/hrp2like.hpp"
#include "legmotion/control/stepper.hpp"
#include "legmotion/model/robot_models.hpp"
#include "legmotion/pattern_generator.hpp"
#include "legmotion/swing/swing_path.hpp"

namespace legmotion {
namespace {

PatternGenerator walk(int steps) {
  PatternGenerator g(testing::hrp2like_config(), GeneratorSettings{}, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0},
                     1.0, 1.0);
  for (int i = 0; i < steps; ++i) {
    Footstep f;
    f.side = i % 2 == 0 ? Side::Right : Side::Left;
    f.pose = Pose2{0.2 * (i + 1), f.side == Side::Right ? -0.095 : 0.095, 0.0};
    f.single_support = 0.8;
    f.double_support = 0.1;
    g.add_footstep(f);
  }
  return g;
}

struct Outcome {
  double min_distance = 1e9;
  bool crossing = false, retimed = false, moved_out = false;
  int crossed_inside_region = 0;  // commanded crossing landings inside the stance's forbidden region
  Pose2 landing0;
  std::string failure;
  int steps = 0;
};

// A push 0.15 s into step 0's swing (right foot): the DCM error then grows as the LIPM makes it,
// e(t) = e0 exp(omega (t - 0.15)), until step 0 touches down (the step captures it).
// The kinematic generator has no stabilizer: the CoP stays on its reference, so the stepper's CoP
// room is 0 here (cop_margin beyond the sole), and (2) takes the whole error.
Outcome run(const StepperSettings& settings, const Eigen::Vector2d& error, long* allocations = nullptr) {
  PatternGenerator g = walk(4);
  StepperSettings s = settings;
  s.cop_margin = 1.0;
  Stepper stepper(g, s);
  Outcome o;
  const double t0 = g.plan().step_start(0);
  for (int k = 0; k < 20; ++k) {  // warm-up outside the counted region
    stepper.update(Eigen::Vector2d::Zero());
    g.step();
  }
  const std::vector<Eigen::Vector2d>& v = g.models()->config().sole_polygon_of(Side::Left);
  const ConvexPolygon sole = ConvexPolygon::from_points(v.data(), static_cast<int>(v.size()));
  const ConvexPolygon region = forbidden_region(Pose2{0.0, 0.095, 0.0}, 0.0, sole, sole, 0.03);
  testing::ScopedAllocationCount counting;
  while (!g.finished()) {
    const double t = g.time() - t0;
    const bool pushed = t > 0.15 && g.steps_completed() == 0;
    const StepperDecision& d =
        stepper.update(pushed ? Eigen::Vector2d(error * std::exp(stepper.omega() * (t - 0.15))) : Eigen::Vector2d::Zero());
    if (d.active && d.step == 0) {
      o.crossing = o.crossing || d.crossing;
      o.retimed = o.retimed || d.retimed;
      o.moved_out = o.moved_out || d.moved_out_of_region;
      if (d.crossing && region.contains_strictly(Eigen::Vector2d(d.landing.x, d.landing.y), 1e-6))
        ++o.crossed_inside_region;
    }
    o.min_distance = std::min(o.min_distance, g.step().min_distance);
  }
  const testing::AllocationCount c = counting.stop();
  if (allocations) *allocations = c.total();
  o.landing0 = g.footprints()[0].realized;
  o.failure = g.failure();
  o.steps = g.steps_completed();
  return o;
}

TEST(Stepper, NoErrorNoChange) {
  const Outcome o = run(StepperSettings{}, Eigen::Vector2d::Zero());
  EXPECT_TRUE(o.failure.empty()) << o.failure;
  EXPECT_NEAR(o.landing0.x, 0.2, 1e-4);  // the sole lands within the generator's tolerance
  EXPECT_NEAR(o.landing0.y, -0.095, 1e-4);
  EXPECT_FALSE(o.crossing);
}

TEST(Stepper, ForwardErrorLengthensTheStep) {
  const Outcome o = run(StepperSettings{}, Eigen::Vector2d(0.01, 0.0));
  EXPECT_TRUE(o.failure.empty()) << o.failure;
  EXPECT_GT(o.landing0.x, 0.2 + 0.03);  // e exp(omega T) with T ~ 0.4-0.65 s: > 2 x e
  EXPECT_LE(o.landing0.x, 0.45 + 1e-9);  // max_forward from the stance sole (at x = 0)
  EXPECT_NEAR(o.landing0.y, -0.095, 1e-4);
}

TEST(Stepper, InwardErrorCrossesTheLegsWhenAllowed) {
  StepperSettings s;
  s.allow_crossing = true;
  const Outcome o = run(s, Eigen::Vector2d(0.0, 0.03));
  std::printf("crossed landing: realized %.4f %.4f (%s)\n", o.landing0.x, o.landing0.y, o.failure.c_str());
  EXPECT_TRUE(o.failure.empty()) << o.failure;
  EXPECT_EQ(o.steps, 4);
  EXPECT_TRUE(o.crossing);  // the stepper commanded a landing left of the left sole's origin
  // ... outside the stance sole's forbidden region (so landing modification A does not push it
  // back); the reach feedback (Eq. 10-11) may still pull an unreachable one back: measured here,
  // commanded y > 0.095, realized (0.361, 0.071) -- what issue 13's prediction is for.
  EXPECT_TRUE(o.moved_out);
  EXPECT_EQ(o.crossed_inside_region, 0);
  EXPECT_GT(o.landing0.y, -0.095 + 0.1);  // far inward of its nominal all the same
  EXPECT_GE(o.min_distance, GeneratorSettings{}.safety_distance - 2e-3);
}

TEST(Stepper, InwardErrorNeverCrossesWhenForbidden) {
  StepperSettings s;
  s.allow_crossing = false;
  const Outcome o = run(s, Eigen::Vector2d(0.0, 0.02));
  EXPECT_TRUE(o.failure.empty()) << o.failure;
  EXPECT_FALSE(o.crossing);
  EXPECT_LE(o.landing0.y, 0.095 - 0.15 + 1e-9);  // at least min_lateral to its own side
}

TEST(Stepper, CycleDoesNotAllocate) {
  long allocations = -1;
  const Outcome o = run(StepperSettings{}, Eigen::Vector2d(0.0, 0.02), &allocations);
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(o.retimed || o.crossing);
}

// A large error toward the standing leg with crossing forbidden: the landing is clamped, the
// swing re-timed -- never below min_single_support in all, never faster than retime_rate periods
// per cycle -- and every change sent is followed (none Frozen or AlreadyLanded: the stepper keeps
// out of the freeze window itself).
TEST(Stepper, RetimingKeepsItsBoundsAndEveryChangeIsFollowed) {
  PatternGenerator g = walk(4);
  StepperSettings s;
  s.allow_crossing = false;
  s.cop_margin = 1.0;  // no stabilizer: no CoP room
  Stepper stepper(g, s);
  const double t0 = g.plan().step_start(0);
  bool retimed = false, frozen_seen = false;
  int refused = 0;
  double last_remaining = 1e9;
  while (!g.finished()) {
    const double t = g.time() - t0;
    const bool pushed = t > 0.1 && g.steps_completed() == 0;
    const StepperDecision& d = stepper.update(pushed ? Eigen::Vector2d(0.0, 0.05) : Eigen::Vector2d::Zero());
    if (d.active && d.step == 0) {
      if (d.retimed) {
        retimed = true;
        // the time to go shrinks by at most (1 + retime_rate) periods per cycle
        EXPECT_GE(d.remaining, last_remaining - (1.0 + s.retime_rate) * 0.005 - 1e-9);
      }
      last_remaining = d.remaining;
      frozen_seen = frozen_seen || d.frozen;
    }
    if (d.sent && d.landing_status != 0) ++refused;
    g.step();
  }
  EXPECT_TRUE(g.failure().empty()) << g.failure();
  EXPECT_TRUE(retimed);
  EXPECT_TRUE(frozen_seen);  // it reached its freeze window and sent nothing there
  EXPECT_EQ(refused, 0);
  EXPECT_GE(g.plan()[0].single_support, s.min_single_support - 1e-9);
  EXPECT_LT(g.plan()[0].single_support, 0.8 - 1e-9);
}

TEST(Stepper, BadSettingsAreRefused) {
  PatternGenerator g = walk(2);
  StepperSettings s;
  s.max_forward = -1.0;
  EXPECT_THROW(Stepper(g, s), InvalidArgument);
  s = StepperSettings{};
  s.max_landing_speed = std::nan("");
  EXPECT_THROW(Stepper(g, s), InvalidArgument);
}

}  // namespace
}  // namespace legmotion
