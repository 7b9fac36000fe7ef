// Generators built on shared, prebuilt RobotModels (a sweep worker's) walk exactly as generators
// built from the config: bit for bit, also after other walks on the same models and while another
// generator on them steps in alternation (nothing carries over through the models' Pinocchio data).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "fixtures/hrp2like.hpp"
#include "legmotion/model/robot_models.hpp"
#include "legmotion/pattern_generator.hpp"
#include "legmotion/verdict/walk_checks.hpp"

namespace legmotion {
namespace {

void add_steps(PatternGenerator& g, double x, double y, double yaw) {
  Footstep f;
  f.side = Side::Left;
  f.pose = Pose2{x, y, yaw};
  f.single_support = 0.7;
  f.double_support = 0.1;
  g.add_footstep(f);
  f.side = Side::Right;
  f.pose = Pose2{x, -0.095, yaw};
  g.add_footstep(f);
}

PatternGenerator from_config(double x, double y, double yaw) {
  PatternGenerator g(testing::hrp2like_config(), GeneratorSettings{}, Pose2{0.0, 0.095, 0.0},
                     Pose2{0.0, -0.095, 0.0}, 0.3, 0.1);
  add_steps(g, x, y, yaw);
  return g;
}

PatternGenerator from_models(const std::shared_ptr<const RobotModels>& m, double x, double y, double yaw) {
  PatternGenerator g(m, GeneratorSettings{}, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}, 0.3, 0.1);
  add_steps(g, x, y, yaw);
  return g;
}

/// Every field a run folder is made of, compared exactly.
void expect_same_output(const CycleOutput& a, const CycleOutput& b) {
  ASSERT_EQ(a.t, b.t);
  EXPECT_EQ(a.q, b.q) << "t = " << a.t;
  EXPECT_EQ(a.qdot, b.qdot);
  EXPECT_EQ(a.waist.matrix(), b.waist.matrix());
  EXPECT_EQ(a.sole[0].matrix(), b.sole[0].matrix());
  EXPECT_EQ(a.sole[1].matrix(), b.sole[1].matrix());
  EXPECT_EQ(a.cog, b.cog);
  EXPECT_EQ(a.zmp_ref, b.zmp_ref);
  EXPECT_EQ(a.relaxation, b.relaxation);
  EXPECT_EQ(a.min_distance, b.min_distance);
  EXPECT_EQ(a.qp_status, b.qp_status);
  EXPECT_EQ(a.footprints_changed, b.footprints_changed);
}

void expect_same_end(const PatternGenerator& a, const PatternGenerator& b) {
  EXPECT_EQ(a.failure(), b.failure());
  EXPECT_EQ(a.steps_completed(), b.steps_completed());
  ASSERT_EQ(a.footprints().size(), b.footprints().size());
  for (std::size_t i = 0; i < a.footprints().size(); ++i) {
    EXPECT_EQ(a.footprints()[i].realized.x, b.footprints()[i].realized.x);
    EXPECT_EQ(a.footprints()[i].realized.y, b.footprints()[i].realized.y);
    EXPECT_EQ(a.footprints()[i].realized.yaw, b.footprints()[i].realized.yaw);
    EXPECT_EQ(a.footprints()[i].by_overlap, b.footprints()[i].by_overlap);
    EXPECT_EQ(a.footprints()[i].by_reach, b.footprints()[i].by_reach);
  }
  EXPECT_EQ(Eigen::MatrixX2d(a.checks().zmp()), Eigen::MatrixX2d(b.checks().zmp()));
  const WalkVerdict va = a.checks().verdict(a.footprints()), vb = b.checks().verdict(b.footprints());
  EXPECT_EQ(va.success, vb.success);
  ASSERT_EQ(va.checks.size(), vb.checks.size());
  for (std::size_t i = 0; i < va.checks.size(); ++i) {
    const double u = va.checks[i].value, v = vb.checks[i].value;
    EXPECT_TRUE(u == v || (std::isnan(u) && std::isnan(v))) << va.checks[i].name << ": " << u << " vs " << v;
  }
}

TEST(RobotModels, SharedModelsWalkExactlyAsModelsOfTheirOwn) {
  const auto models = std::make_shared<const RobotModels>(testing::hrp2like_config());
  // Used before by another walk (a different landing: reach and overlap modifications)...
  {
    PatternGenerator before = from_models(models, 0.45, -0.05, 0.5);
    while (!before.finished()) before.step();
  }
  // ...and stepping in alternation with a third generator on the same models.
  PatternGenerator shared = from_models(models, 0.25, 0.15, 0.3);
  PatternGenerator other = from_models(models, 0.1, 0.3, -0.4);
  PatternGenerator fresh = from_config(0.25, 0.15, 0.3);
  EXPECT_EQ(shared.models(), models);
  expect_same_output(shared.output(), fresh.output());
  int cycles = 0;
  while (!fresh.finished()) {
    ASSERT_FALSE(shared.finished());
    if (!other.finished()) other.step();
    expect_same_output(shared.step(), fresh.step());
    ++cycles;
  }
  EXPECT_TRUE(shared.finished());
  EXPECT_GT(cycles, 300);
  expect_same_end(shared, fresh);
  // The third walk, too, equals its own fresh walk.
  PatternGenerator other_fresh = from_config(0.1, 0.3, -0.4);
  while (!other.finished()) other.step();
  while (!other_fresh.finished()) other_fresh.step();
  expect_same_output(other.output(), other_fresh.output());
  expect_same_end(other, other_fresh);
}

TEST(RobotModels, RefusesMissingModels) {
  try {
    PatternGenerator g(std::shared_ptr<const RobotModels>(), GeneratorSettings{}, Pose2{0.0, 0.095, 0.0},
                       Pose2{0.0, -0.095, 0.0});
    FAIL() << "null models accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "models");
  }
  const auto legs_only = std::make_shared<const RobotModels>(testing::hrp2like_config(), false);
  EXPECT_FALSE(legs_only->whole_body());
  try {
    PatternGenerator g(legs_only, GeneratorSettings{}, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0});
    FAIL() << "checks without the whole-body model accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "models");
  }
  GeneratorSettings no_checks;
  no_checks.checks = false;
  PatternGenerator g(legs_only, no_checks, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0});
  EXPECT_FALSE(g.has_checks());
  EXPECT_THROW(RobotModels(RobotConfig{}), InvalidArgument);
}

}  // namespace
}  // namespace legmotion
