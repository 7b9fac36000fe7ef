// The correction interface of PatternGenerator (corrected_command.hpp): zero corrections give the
// reference exactly, a waist offset moves the commanded waist by the offset with the constraints
// held, a tilt tilts the commanded support sole, the reference and its footprints never move, and
// a cycle with corrections does not allocate.
#include <gtest/gtest.h>

#include <cmath>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/hrp2like.hpp"
#include "legmotion/model/robot_model.hpp"
#include "legmotion/pattern_generator.hpp"

namespace legmotion {
namespace {

PatternGenerator straight_walk(int steps) {
  PatternGenerator g(testing::hrp2like_config(), GeneratorSettings{}, Pose2{0.0, 0.095, 0.0},
                     Pose2{0.0, -0.095, 0.0}, 0.6, 0.6);
  for (int i = 0; i < steps; ++i) {
    Footstep f;
    f.side = i % 2 == 0 ? Side::Right : Side::Left;
    f.pose = Pose2{0.2 * (i + 1), f.side == Side::Right ? -0.095 : 0.095, 0.0};
    g.add_footstep(f);
  }
  return g;
}

TEST(CorrectedCommand, ZeroCorrectionsReproduceTheReference) {
  PatternGenerator g = straight_walk(3);
  g.set_corrections(GeneratorCorrections{});
  double worst = 0.0;
  while (!g.finished()) {
    const CycleOutput& o = g.step();
    worst = std::max(worst, (g.command().q - o.q).cwiseAbs().maxCoeff());
  }
  EXPECT_TRUE(g.command().active);
  EXPECT_LE(worst, 1e-12);
}

TEST(CorrectedCommand, WaistOffsetMovesTheCommandWithConstraintsHeld) {
  PatternGenerator ref = straight_walk(4);
  PatternGenerator g = straight_walk(4);
  const RobotModel& m = g.model();
  GeneratorCorrections c;
  c.waist_offset = Eigen::Vector3d(0.01, -0.015, 0.0);
  g.set_corrections(c);
  const double ds = g.settings().safety_distance;
  double worst_offset = 0.0, min_d = 1e9, max_ratio = 0.0, max_step = 0.0;
  Vector12 q_prev = g.command().q;
  int k = 0;
  while (!g.finished()) {
    ref.step();
    const CycleOutput& o = g.step();
    const CommandOutput& cmd = g.command();
    // The reference is unchanged by the corrections.
    ASSERT_LE((o.q - ref.output().q).cwiseAbs().maxCoeff(), 1e-12);
    ++k;
    if (k > 40) {  // after the 0.2 m/s ramp (1.5 cm: 15 cycles) and the QP's convergence
      const Eigen::Vector3d d = cmd.waist.translation() - o.waist.translation();
      worst_offset = std::max(worst_offset, (d - c.waist_offset).norm());
    }
    min_d = std::min(min_d, cmd.min_distance);
    for (int j = 0; j < 12; ++j) {
      EXPECT_GE(cmd.q[j], m.lower_limits()[j] - 1e-9);
      EXPECT_LE(cmd.q[j], m.upper_limits()[j] + 1e-9);
      max_ratio = std::max(max_ratio, std::abs(cmd.qdot[j]) / m.velocity_limits()[j]);
    }
    max_step = std::max(max_step, (cmd.q - q_prev).cwiseAbs().maxCoeff());
    q_prev = cmd.q;
  }
  EXPECT_TRUE(g.failure().empty()) << g.failure();
  EXPECT_LE(worst_offset, 2e-3) << "commanded waist - reference waist vs the requested offset";
  EXPECT_GE(min_d, ds - 1e-3);
  EXPECT_LE(max_ratio, 1.0 + 1e-9);
  // No jump: the command moves at most the joint velocity limit times dt per cycle.
  EXPECT_LE(max_step, m.velocity_limits().maxCoeff() * g.settings().control_period + 1e-12);
  // Footprints are the reference's.
  for (std::size_t i = 0; i < g.footprints().size(); ++i) {
    EXPECT_DOUBLE_EQ(g.footprints()[i].realized.x, ref.footprints()[i].realized.x);
    EXPECT_DOUBLE_EQ(g.footprints()[i].realized.y, ref.footprints()[i].realized.y);
  }
}

TEST(CorrectedCommand, SupportTiltTiltsTheCommandedSupportSole) {
  PatternGenerator g = straight_walk(2);
  GeneratorCorrections c;
  c.support_tilt = Eigen::Vector2d(0.0, 0.02);  // pitch 0.02 rad
  g.set_corrections(c);
  for (int k = 0; k < 60; ++k) g.step();  // initial double support (0.6 s)
  const CommandOutput& cmd = g.command();
  const CycleOutput& o = g.output();
  // The waist keeps its world orientation: relative to the commanded (tilted) support sole it is
  // rotated by -0.02 rad about y, so the command's sole-to-waist relation differs from the
  // reference's by that tilt.
  const Eigen::Matrix3d Rs_cmd = cmd.sole[index(o.support)].linear();
  const Eigen::Matrix3d rel_cmd = Rs_cmd.transpose() * cmd.waist.linear();
  const Eigen::Matrix3d rel_ref = o.sole[index(o.support)].linear().transpose() * o.waist.linear();
  const Eigen::AngleAxisd diff(rel_ref.transpose() * rel_cmd);
  EXPECT_NEAR(diff.angle(), 0.02, 2e-3);
  EXPECT_NEAR(std::abs(diff.axis().y()), 1.0, 1e-2);
  EXPECT_NEAR((cmd.waist.translation() - o.waist.translation()).norm(), 0.0, 2e-3);
}

TEST(CorrectedCommand, RejectsLargeCorrections) {
  GeneratorCorrections c;
  c.support_tilt = Eigen::Vector2d(0.5, 0.0);
  EXPECT_THROW(c.validate(), InvalidArgument);
  c = GeneratorCorrections{};
  c.waist_offset.x() = std::nan("");
  EXPECT_THROW(c.validate(), InvalidArgument);
}

TEST(CorrectedCommand, CycleWithCorrectionsDoesNotAllocate) {
  PatternGenerator g = straight_walk(4);
  g.enable_corrections();
  for (int k = 0; k < 20; ++k) g.step();
  GeneratorCorrections c;
  long cycles = 0;
  testing::ScopedAllocationCount counting;
  while (!g.finished()) {
    c.waist_offset.x() = 0.005 * std::sin(0.01 * cycles);
    c.support_tilt.y() = 0.01 * std::cos(0.02 * cycles);
    g.set_corrections(c);
    g.step();
    ++cycles;
  }
  const testing::AllocationCount n = counting.stop();
  EXPECT_GT(cycles, 500);
  EXPECT_EQ(n.total(), 0);
}

}  // namespace
}  // namespace legmotion
