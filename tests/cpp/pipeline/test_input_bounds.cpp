// The documented input bounds (input_bounds.hpp) are refused by the C++ validation itself, as
// the scenario loader refuses them: footsteps and the start stance (FootstepPlan, Footstep),
// the generator settings, the robot config. Each refusal names the field.
#include "legmotion/input_bounds.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "fixtures/hrp2like.hpp"
#include "legmotion/footstep_plan.hpp"
#include "legmotion/model/robot_config.hpp"
#include "legmotion/pattern_generator.hpp"

namespace legmotion {
namespace {

// The field an InvalidArgument names, or "" when f() does not throw one.
std::string refused_field(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.field();
  }
  return "";
}

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Footstep step_at(double x, double y, double yaw) {
  Footstep f;
  f.side = Side::Right;
  f.pose = Pose2{x, y, yaw};
  return f;
}

TEST(InputBounds, FootstepPosesBeyondTheBoundsAreRefused) {
  FootstepPlan plan(Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}, 1.0, 1.0, 0.005);
  const double bad[] = {1e308, -1e308, 1e155, 1e4 + 1.0, kInf, kNaN};
  for (double v : bad) {
    SCOPED_TRACE(v);
    EXPECT_EQ(refused_field([&] { plan.push_back(step_at(v, 0.0, 0.0)); }), "footsteps[0].x");
    EXPECT_EQ(refused_field([&] { plan.push_back(step_at(0.0, v, 0.0)); }), "footsteps[0].y");
    EXPECT_EQ(refused_field([&] { step_at(v, 0.0, 0.0).validate(); }), "pose.x");
    EXPECT_EQ(refused_field([&] { FootstepPlan(Pose2{v, 0.0, 0.0}, Pose2{}, 1.0, 1.0); }), "start.left.x");
  }
  EXPECT_EQ(refused_field([&] { plan.push_back(step_at(0.1, -0.1, 2.0 * M_PI + 1e-6)); }), "footsteps[0].yaw");
  EXPECT_EQ(refused_field([&] { step_at(0.1, -0.1, -7.0).validate(); }), "pose.yaw");
  // The bounds themselves are accepted (360 deg is 2 pi as the scenario loader converts it).
  EXPECT_EQ(refused_field([&] { step_at(1e4, -1e4, 2.0 * M_PI).validate(); }), "");
  plan.push_back(step_at(0.1, -0.095, -2.0 * M_PI));
  EXPECT_EQ(plan.size(), 1u);
  // A change of landing is checked the same way, and leaves the footstep as it was.
  EXPECT_EQ(refused_field([&] { plan.set_landing(0, Pose2{1e308, 0.0, 0.0}); }), "footsteps[0].x");
  EXPECT_EQ(plan[0].pose.x, 0.1);
}

TEST(InputBounds, FootstepTimingAndHeightBeyondTheBoundsAreRefused) {
  FootstepPlan plan(Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}, 1.0, 1.0, 0.005);
  Footstep f = step_at(0.1, -0.095, 0.0);
  f.single_support = 1e6;
  EXPECT_EQ(refused_field([&] { plan.push_back(f); }), "footsteps[0].single_support");
  f.single_support = 0.7;
  f.double_support = 61.0;
  EXPECT_EQ(refused_field([&] { f.validate(); }), "double_support");
  f.double_support = 0.1;
  f.step_height = 0.31;
  EXPECT_EQ(refused_field([&] { plan.push_back(f); }), "footsteps[0].step_height");
  f.step_height = 0.07;
  plan.push_back(f);
  EXPECT_EQ(refused_field([&] { plan.set_timing(0, 1e6, 0.1); }), "footsteps[0].single_support");
  EXPECT_EQ(refused_field([&] { FootstepPlan(Pose2{}, Pose2{}, 1e308, 1.0); }), "initial_double_support");
}

TEST(InputBounds, GeneratorSettingsBeyondTheScenarioBoundsAreRefused) {
  EXPECT_EQ(refused_field([] { GeneratorSettings().validate(); }), "");
  auto with = [](const std::function<void(GeneratorSettings&)>& set) {
    GeneratorSettings s;
    set(s);
    return refused_field([&] { s.validate(); });
  };
  // Below 1 ms the preview control's Riccati iteration does not converge (a RuntimeError later).
  EXPECT_EQ(with([](GeneratorSettings& s) { s.control_period = 1e-6; }), "control_period");
  EXPECT_EQ(with([](GeneratorSettings& s) { s.control_period = 0.06; }), "control_period");
  EXPECT_EQ(with([](GeneratorSettings& s) { s.control_period = kNaN; }), "control_period");
  EXPECT_EQ(with([](GeneratorSettings& s) { s.control_period = bounds::kMinControlPeriod; }), "");
  EXPECT_EQ(with([](GeneratorSettings& s) { s.safety_distance = 0.6; s.interaction_distance = 1.0; }),
            "safety_distance");
  EXPECT_EQ(with([](GeneratorSettings& s) { s.interaction_distance = 1e308; }), "interaction_distance");
  EXPECT_EQ(with([](GeneratorSettings& s) { s.damping = 1e3; }), "damping");
  EXPECT_EQ(with([](GeneratorSettings& s) { s.foot_margin = 1e308; }), "foot_margin");
}

TEST(InputBounds, RobotConfigsBeyondTheLoaderBoundsAreRefused) {
  EXPECT_EQ(refused_field([] { testing::hrp2like_config().validate(); }), "");
  auto with = [](const std::function<void(RobotConfig&)>& set) {
    RobotConfig c = testing::hrp2like_config();
    set(c);
    return refused_field([&] { c.validate(); });
  };
  EXPECT_EQ(with([](RobotConfig& c) { c.collision_spheres[0].radius = 1e308; }), "collision_spheres[0].radius");
  EXPECT_EQ(with([](RobotConfig& c) { c.collision_spheres[1].center.x() = 3.0; }), "collision_spheres[1].center");
  EXPECT_EQ(with([](RobotConfig& c) { c.sole_polygon = {{1e3, 1.0}, {-1e3, 1.0}, {-1e3, -1.0}, {1e3, -1.0}}; }),
            "sole_polygon[0]");
  EXPECT_EQ(with([](RobotConfig& c) { c.sole_polygon = {{0.001, 0.001}, {-0.001, 0.001}, {-0.001, -0.001}}; }),
            "sole_polygon");
  EXPECT_EQ(with([](RobotConfig& c) { c.half_sitting[3] = 7.0; }), "half_sitting_deg");
  EXPECT_EQ(with([](RobotConfig& c) { c.joint_limits["LLEG_KNEE"].velocity = 1e6; }),
            "joint_limits.LLEG_KNEE.velocity");
  EXPECT_EQ(with([](RobotConfig& c) { c.joint_limits["LLEG_KNEE"].upper = 1e308; }), "joint_limits.LLEG_KNEE.upper");
  EXPECT_EQ(with([](RobotConfig& c) { c.locked_joints["HEAD_P"] = 1e308; }), "locked_joints.HEAD_P");
}

}  // namespace
}  // namespace legmotion
