// One control cycle (generator_cycle.hpp): the swing sole's velocity-step limit (issue 13 item
// 3f). Where a collision damper stops holding the swing sole, e falls to 0 and the sole would
// snap back to its reference at the task gain; with GeneratorSettings::swing_velocity_step the
// commanded horizontal sole velocity changes by at most that step per cycle before the final
// approach, and the legs stay at least d_s apart as without it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fixtures/hrp2like.hpp"
#include "legmotion/pattern_generator.hpp"

namespace legmotion {
namespace {

struct Walked {
  double max_step_before_final = 0.0;  ///< [m/s] largest change of the swing sole's xy velocity in one cycle
  double min_distance = 1e9;
  bool ok = false;
};

// scenarios/deeply_cross_legged_far.yaml (0.8 s single support, t_offset = 0.16 s)
Walked far_walk(double step_limit) {
  GeneratorSettings s;
  s.checks = false;
  s.swing_velocity_step = step_limit;
  PatternGenerator g(testing::hrp2like_config(), s, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}, 1.0, 1.0);
  const double xs[5] = {0.30, 0.60, 0.90, 1.20, 1.20}, ys[5] = {0.03, 0.07, -0.02, -0.10, 0.09};
  for (int i = 0; i < 5; ++i) {
    Footstep f;
    f.side = i % 2 == 0 ? Side::Left : Side::Right;
    f.pose = Pose2{xs[i], ys[i], 0.0};
    f.single_support = 0.8;
    f.double_support = 0.1;
    g.add_footstep(f);
  }
  Walked w;
  const double dt = s.control_period;
  Eigen::Vector2d prev_p = Eigen::Vector2d::Zero(), prev_v = Eigen::Vector2d::Zero();
  int in_swing = 0;  // consecutive single-support cycles of the current swing
  while (!g.finished()) {
    const CycleOutput& o = g.step();
    w.min_distance = std::min(w.min_distance, o.min_distance);
    const bool single = o.phase.single();
    if (!single) {
      in_swing = 0;
      continue;
    }
    const Eigen::Vector2d p = o.sole[index(other(o.support))].translation().head<2>();
    const Eigen::Vector2d v = (p - prev_p) / dt;
    const double remaining = g.plan().landing_time(static_cast<std::size_t>(o.phase.step)) - o.t;
    if (in_swing >= 2 && remaining > 0.16 + 1e-9)
      w.max_step_before_final = std::max(w.max_step_before_final, (v - prev_v).norm());
    prev_p = p;
    prev_v = v;
    ++in_swing;
  }
  w.ok = g.failure().empty();
  return w;
}

TEST(GeneratorCycle, SwingVelocityStepIsLimitedBeforeTheFinalApproach) {
  const Walked limited = far_walk(0.08);
  const Walked free = far_walk(0.0);
  ASSERT_TRUE(limited.ok && free.ok);
  // The sole positions are the cycle's kinematics at q + qdot dt: within a few mm/s of J qdot.
  EXPECT_LE(limited.max_step_before_final, 0.08 + 0.01);
  EXPECT_GT(free.max_step_before_final, 0.08 + 0.01);  // the damper's hand-back (measured 110 mm/s)
  // The dampers stay hard constraints: the distance guarantee holds as without the limit.
  EXPECT_GE(limited.min_distance, GeneratorSettings{}.safety_distance - 1e-9);
  EXPECT_GE(free.min_distance, GeneratorSettings{}.safety_distance - 1e-9);
}

}  // namespace
}  // namespace legmotion
