// The walking stabilizer (stabilizer.hpp): quiet when the readings agree with the reference, the
// sign of each stage, the desired ZMP inside the support polygon, the support it predicts for
// the commanded cycle, no allocation per cycle.
#include <gtest/gtest.h>

#include <cmath>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/hrp2like.hpp"
#include "legmotion/control/control_loop.hpp"
#include "legmotion/control/stabilizer.hpp"
#include "legmotion/pattern_generator.hpp"

namespace legmotion {
namespace {

PatternGenerator walk() {
  PatternGenerator g(testing::hrp2like_config(), GeneratorSettings{}, Pose2{0.0, 0.095, 0.0},
                     Pose2{0.0, -0.095, 0.0}, 0.6, 0.6);
  for (int i = 0; i < 3; ++i) {
    Footstep f;
    f.side = i % 2 == 0 ? Side::Right : Side::Left;
    f.pose = Pose2{0.2 * (i + 1), f.side == Side::Right ? -0.095 : 0.095, 0.0};
    g.add_footstep(f);
  }
  return g;
}

constexpr double kWeight = 58.0 * 9.81;

// Readings of a robot that follows its reference exactly, its waist tilted by `pitch` about the
// world y axis; each loaded foot carries `share` of the weight with its CoP at `cop` (sole frame).
Sensors readings(const CycleOutput& o, double pitch, const Eigen::Vector2d cop[2], const double share[2],
                 double pitch_rate = 0.0) {
  Sensors s;
  s.t = o.t;
  s.q = o.q;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix() * o.waist.linear();
  s.accelerometer = R.transpose() * Eigen::Vector3d(0, 0, 9.81);
  s.gyro = R.transpose() * Eigen::Vector3d(0, pitch_rate, 0);
  const double h = 0.105;
  for (int i = 0; i < 2; ++i) {
    const double fz = share[i] * kWeight;
    s.ft[i].force = Eigen::Vector3d(0, 0, fz);
    // the moment about the sensor of the force at the CoP: (p - s) x f, p = (cop, 0), s = (0, 0, h)
    s.ft[i].torque = Eigen::Vector3d(cop[i].x(), cop[i].y(), -h).cross(Eigen::Vector3d(0, 0, fz));
  }
  return s;
}

// The point of the hrp2like sole rectangle (x in [-0.077, 0.14], |y| <= 0.069, sole frame) nearest
// to p, 1 cm inside (the stabilizer's default margin).
Eigen::Vector2d clip_to_sole(const Eigen::Vector2d& p) {
  return Eigen::Vector2d(std::min(0.13, std::max(-0.067, p.x())), std::min(0.059, std::max(-0.059, p.y())));
}

// The reference's own load: zmp_ref on the loaded feet, shared as the stabilizer's distribution
// shares it (each foot's point nearest to it, the load by the distances to those points).
Sensors nominal(const CycleOutput& o, double pitch = 0.0, double pitch_rate = 0.0) {
  Eigen::Vector2d cop[2];
  double share[2], dist[2];
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d p = o.sole[i].inverse() * Eigen::Vector3d(o.zmp_ref.x(), o.zmp_ref.y(), 0.0);
    cop[i] = clip_to_sole(p.head<2>());
    dist[i] = (p.head<2>() - cop[i]).norm();
  }
  if (o.double_support) {
    share[0] = dist[0] + dist[1] > 1e-9 ? dist[1] / (dist[0] + dist[1]) : 0.5;
    share[1] = 1.0 - share[0];
  } else {
    share[index(o.support)] = 1.0;
    share[index(other(o.support))] = 0.0;
  }
  return readings(o, pitch, cop, share, pitch_rate);
}

TEST(Stabilizer, QuietWhenTheReadingsAgreeWithTheReference) {
  PatternGenerator g = walk();
  Stabilizer st(g);
  ControlLoop loop(g, ControlLoopSettings{}, &st);
  for (int k = 0; k < 200; ++k) loop.calibrate(nominal(g.output()));
  for (int k = 0; k < 100; ++k) loop.cycle(nominal(g.output()));  // standing, initial double support
  // (the DCM error left is the low-passed kinematic velocity against the raw reference one)
  EXPECT_LE(st.state().dcm_error.norm(), 3e-3);
  EXPECT_LE((st.state().desired_zmp - g.output().zmp_ref).norm(), 6e-3);
  EXPECT_LE(g.command().applied.support_tilt.norm(), 2e-3);
  EXPECT_LE(std::abs(g.command().applied.waist_offset.z()), 1e-3);
}

TEST(Stabilizer, TiltedForwardTheDcmAndTheDesiredZmpMoveForward) {
  PatternGenerator g = walk();
  StabilizerSettings ss;
  ss.dcm_integral_gain = 0.0;
  Stabilizer st(g, ss);
  ControlLoop loop(g, ControlLoopSettings{}, &st);
  for (int k = 0; k < 200; ++k) loop.calibrate(nominal(g.output()));
  for (int k = 0; k < 40; ++k) loop.cycle(nominal(g.output(), 0.0));
  // The IMU reads the waist pitching 1 deg forward (toward +x) over 0.2 s while the kinematics say
  // upright: the COM is ahead of the reference, the desired ZMP goes forward to catch it.
  for (int k = 1; k <= 40; ++k) loop.cycle(nominal(g.output(), 0.0175 * k / 40.0, 0.0175 / 0.2));
  for (int k = 0; k < 10; ++k) loop.cycle(nominal(g.output(), 0.0175));
  EXPECT_GT(st.state().dcm_error.x(), 0.005);
  EXPECT_GT(st.state().desired_zmp.x() - g.output().zmp_ref.x(), 0.005);
}

TEST(Stabilizer, FootDampingTiltsTheSoleTowardTheTargetCop) {
  PatternGenerator g = walk();
  StabilizerSettings ss;
  ss.dcm_feedback = false;
  Stabilizer st(g, ss);
  ControlLoop loop(g, ControlLoopSettings{}, &st);
  while (g.output().double_support) loop.cycle(nominal(g.output()));
  // Single support on the left foot, the measured CoP 3 cm behind and 2 cm left of the target:
  // the sole pitches toe-down (+ pitch) and rolls its right edge down (+ roll lifts the left).
  const Side sup = g.output().support;
  for (int k = 0; k < 20; ++k) {
    const CycleOutput& o = g.output();
    const Eigen::Vector3d pd = o.sole[index(o.support)].inverse() * Eigen::Vector3d(o.zmp_ref.x(), o.zmp_ref.y(), 0);
    Eigen::Vector2d cop[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
    cop[index(o.support)] = Eigen::Vector2d(pd.x() - 0.03, pd.y() + 0.02);
    double share[2] = {0.0, 0.0};
    share[index(o.support)] = 1.0;
    loop.cycle(readings(o, 0.0, cop, share));
  }
  ASSERT_EQ(g.output().support, sup);
  EXPECT_GT(st.state().tilt[index(sup)].y(), 0.0);
  EXPECT_GT(st.state().tilt[index(sup)].x(), 0.0);
  EXPECT_GT(g.command().applied.support_tilt.y(), 0.0);
  EXPECT_LE(st.state().tilt[index(sup)].cwiseAbs().maxCoeff(), ss.max_tilt);
}

TEST(Stabilizer, ForceDifferenceAndLandingAdmittanceLiftTheOverloadedSole) {
  PatternGenerator g = walk();
  StabilizerSettings ss;
  ss.dcm_feedback = false;
  ss.foot_damping = false;
  ss.sag_compensation = false;  // the readings have no sag: the sole in the air aims at zero
  Stabilizer st(g, ss);
  ControlLoop loop(g, ControlLoopSettings{}, &st);
  // Initial double support; the right (other) sole carries 20 % of the weight more than the
  // distribution asks: it goes up relative to the left (the QP's frame).
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector2d cop[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
    const double right = std::min(1.0, st.state().force_target[1] / kWeight + 0.2);
    const double share[2] = {1.0 - right, right};
    loop.cycle(readings(g.output(), 0.0, cop, share));
  }
  EXPECT_GT(g.command().applied.other_sole_offset.z(), 1e-5);
  // Single support: the swinging right sole touches with 100 N: it yields (goes up).
  while (g.output().double_support) loop.cycle(nominal(g.output()));
  for (int k = 0; k < 60; ++k) loop.cycle(nominal(g.output()));  // in the air: back to zero
  EXPECT_LE(std::abs(st.state().height[1]), 1e-5);
  const double before = g.command().applied.other_sole_offset.z();
  for (int k = 0; k < 10; ++k) {
    const Eigen::Vector2d cop[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
    const double share[2] = {1.0 - 100.0 / kWeight, 100.0 / kWeight};
    loop.cycle(readings(g.output(), 0.0, cop, share));
  }
  EXPECT_GT(st.state().height[1], 1e-5);
  EXPECT_GT(g.command().applied.other_sole_offset.z() - before, 1e-5);
}

TEST(Stabilizer, PredictsTheSupportOfTheCommandedCycleAndKeepsTheZmpInside) {
  PatternGenerator g = walk();
  Stabilizer st(g);
  ControlLoop loop(g, ControlLoopSettings{}, &st);
  int k = 0;
  while (!g.finished() && k < 2000) {
    loop.cycle(nominal(g.output(), 0.2));  // a huge tilt: p_d saturates at the polygon
    const CycleOutput& r = g.output();
    ASSERT_EQ(st.state().double_support, r.double_support) << "t = " << r.t;
    if (!r.double_support) {
      ASSERT_EQ(st.state().support, r.support) << "t = " << r.t;
      const Eigen::Vector3d p = r.sole[index(r.support)].inverse() *
                                Eigen::Vector3d(st.state().desired_zmp.x(), st.state().desired_zmp.y(), 0);
      // inside the sole rectangle (hrp2like: x in [-0.077, 0.14], |y| <= 0.069)
      EXPECT_LE(p.x(), 0.14 + 1e-6);
      EXPECT_GE(p.x(), -0.077 - 1e-6);
      EXPECT_LE(std::abs(p.y()), 0.069 + 1e-6);
    }
    ++k;
  }
  EXPECT_TRUE(g.finished());
}

TEST(Stabilizer, RefusesBadSettings) {
  StabilizerSettings s;
  s.cop_damping = 0.0;
  EXPECT_THROW(s.validate(), InvalidArgument);
  s = StabilizerSettings{};
  s.max_tilt = 0.5;
  EXPECT_THROW(s.validate(), InvalidArgument);
  s = StabilizerSettings{};
  s.dcm_gain = std::nan("");
  EXPECT_THROW(s.validate(), InvalidArgument);
}

TEST(Stabilizer, CycleDoesNotAllocate) {
  PatternGenerator g = walk();
  Stabilizer st(g);
  ControlLoop loop(g, ControlLoopSettings{}, &st);
  for (int k = 0; k < 20; ++k) loop.cycle(nominal(g.output()));
  long cycles = 0;
  testing::ScopedAllocationCount counting;
  while (!g.finished()) {
    loop.cycle(nominal(g.output(), 0.005 * std::sin(0.05 * cycles)));
    ++cycles;
  }
  const testing::AllocationCount n = counting.stop();
  EXPECT_GT(cycles, 300);
  EXPECT_EQ(n.total(), 0);
}

}  // namespace
}  // namespace legmotion
