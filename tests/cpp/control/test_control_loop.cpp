// The control loop around the pattern generator (control_loop.hpp): with the pass-through
// controller the command is the generator's output, the generator's own state never depends on
// the readings, a whole walk of cycles with noisy readings does not allocate.
#include <gtest/gtest.h>

#include <cmath>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/hrp2like.hpp"
#include "legmotion/control/control_loop.hpp"
#include "legmotion/control/sensor_model.hpp"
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

Sensors standing(const CycleOutput& o, double weight, double tilt) {
  Sensors s;
  s.t = o.t;
  s.q = o.q;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix() * o.waist.linear();
  s.accelerometer = R.transpose() * Eigen::Vector3d(0, 0, 9.81);
  s.ft[0].force.z() = s.ft[1].force.z() = 0.5 * weight;
  return s;
}

class ShiftWaist final : public Controller {
 public:
  void compute(const ControllerInput&, GeneratorCorrections& out) override {
    out = GeneratorCorrections{};
    out.waist_offset.y() = 0.01;
  }
  const char* name() const override { return "shift"; }
};

TEST(ControlLoop, PassThroughCommandsTheReferenceWhateverTheReadings) {
  PatternGenerator a = straight_walk(2), b = straight_walk(2);
  ControlLoop loop(a);
  const double w = a.model().total_mass() * 9.81;
  while (!b.finished()) {
    b.step();
    // Readings of a robot tilted by 5 deg: the estimator sees it, the generator does not.
    const CommandOutput& c = loop.cycle(standing(a.output(), w, 0.087));
    ASSERT_LE((c.q - b.output().q).cwiseAbs().maxCoeff(), 1e-12);
    ASSERT_LE((a.output().q - b.output().q).cwiseAbs().maxCoeff(), 0.0);
  }
  EXPECT_NEAR(loop.state().base_tilt, 0.087, 1e-3);
  EXPECT_TRUE(loop.state().contacts.contact[0] && loop.state().contacts.contact[1]);
}

TEST(ControlLoop, ControllerCorrectionsReachTheCommand) {
  PatternGenerator g = straight_walk(2);
  ShiftWaist shift;
  ControlLoop loop(g, ControlLoopSettings{}, &shift);
  const double w = g.model().total_mass() * 9.81;
  for (int k = 0; k < 60; ++k) loop.cycle(standing(g.output(), w, 0.0));
  EXPECT_NEAR(g.command().waist.translation().y() - g.output().waist.translation().y(), 0.01, 1e-3);
  EXPECT_NEAR(g.command().applied.waist_offset.y(), 0.01, 1e-12);
}

TEST(ControlLoop, CycleDoesNotAllocate) {
  PatternGenerator g = straight_walk(4);
  ControlLoop loop(g);
  SensorModel noise;
  Sensors reading;
  const double w = g.model().total_mass() * 9.81;
  for (int k = 0; k < 20; ++k) {
    noise.apply(standing(g.output(), w, 0.0), reading);
    loop.cycle(reading);
  }
  long cycles = 0;
  testing::ScopedAllocationCount counting;
  while (!g.finished()) {
    const Sensors truth = standing(g.output(), w, 0.01);
    noise.apply(truth, reading);
    loop.cycle(reading);
    ++cycles;
  }
  const testing::AllocationCount n = counting.stop();
  EXPECT_GT(cycles, 500);
  EXPECT_EQ(n.total(), 0);
}

TEST(SensorModel, NoiseLevelsAndQuantization) {
  SensorModel m;
  Sensors truth, r;
  truth.q.setConstant(0.123456789);
  double sg = 0, sf = 0, mg = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    m.apply(truth, r);
    mg += r.gyro.x() / n;
    sg += (r.gyro.x() - 0.002) * (r.gyro.x() - 0.002) / n;
    sf += r.ft[0].force.z() * r.ft[0].force.z() / n;
  }
  EXPECT_NEAR(mg, 0.002, 2e-4);
  EXPECT_NEAR(std::sqrt(sg), 0.005, 3e-4);
  EXPECT_NEAR(std::sqrt(sf), 0.5, 3e-2);
  const double step = 2 * M_PI / 65536.0;
  EXPECT_NEAR(std::remainder(r.q[0], step), 0.0, 1e-12);
  EXPECT_LE(std::abs(r.q[0] - truth.q[0]), step / 2 + 1e-15);
}

}  // namespace
}  // namespace legmotion
