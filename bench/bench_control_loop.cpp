// Timing of the closed loop's per-cycle controller path (docs/simulation.md): state estimation
// (BaseEstimator, ContactEstimator), the controller, the corrected command (the second QP of
// corrected_command.hpp) and the whole ControlLoop::cycle including PatternGenerator::step, on
// a straight hrp2like walk with synthetic sensor readings (through SensorModel, noise on), and
// the heap allocations per cycle; with the pass-through controller, then with the stabilizer
// (docs/stabilizer.md, "stabilizer" in the output). Prints JSON on stdout.
//
// Usage: bench_control_loop [--passes N]
#define LEGMOTION_ALLOCATION_COUNTER_NO_TEST
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/hrp2like.hpp"
#include "legmotion/control/control_loop.hpp"
#include "legmotion/control/sensor_model.hpp"
#include "legmotion/control/stabilizer.hpp"
#include "legmotion/model/robot_model.hpp"
#include "legmotion/pattern_generator.hpp"

using namespace legmotion;

namespace {

PatternGenerator straight_walk(int steps) {
  PatternGenerator g(testing::hrp2like_config(), GeneratorSettings{}, Pose2{0.0, 0.095, 0.0},
                     Pose2{0.0, -0.095, 0.0}, 1.0, 1.0);
  for (int i = 0; i < steps; ++i) {
    Footstep f;
    f.side = i % 2 == 0 ? Side::Right : Side::Left;
    f.pose = Pose2{0.2 * (i + 1), f.side == Side::Right ? -0.095 : 0.095, 0.0};
    g.add_footstep(f);
  }
  return g;
}

struct Stats {
  double median = 0, p99 = 0, max = 0;
};
Stats stats(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = v[v.size() / 2];
  s.p99 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * v.size()))];
  s.max = v.back();
  return s;
}

// Readings a robot standing on its generator's trajectory would give (exact), before noise.
void synthetic(const CycleOutput& o, double mass, Sensors& s) {
  s.t = o.t;
  s.q = o.q;
  s.gyro.setZero();
  s.accelerometer = o.waist.linear().transpose() * Eigen::Vector3d(0, 0, 9.81);
  const double w = mass * 9.81;
  const double share_left = o.double_support ? 0.5 : (o.support == Side::Left ? 1.0 : 0.0);
  for (int i = 0; i < 2; ++i) {
    const double fz = (i == 0 ? share_left : 1.0 - share_left) * w;
    s.ft[i].force = Eigen::Vector3d(0.0, 0.0, fz);
    s.ft[i].torque = Eigen::Vector3d(0.01 * fz, -0.01 * fz, 0.0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int passes = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--passes" && i + 1 < argc) passes = std::atoi(argv[++i]);
  }
  struct Run {
    std::vector<double> est, ctrl, gen_us, cmd_us, total;
    long alloc = 0, cycles_counted = 0;
  };
  auto run = [&](bool stabilizer, Run& R) {
    for (int p = 0; p < passes; ++p) {
      PatternGenerator g = straight_walk(8);
      Stabilizer stab(g);
      ControlLoop loop(g, ControlLoopSettings{}, stabilizer ? &stab : nullptr);
      SensorModel noise;
      Sensors truth, reading;
      const double mass = g.model().total_mass();
      int k = 0;
      while (!g.finished()) {
        synthetic(g.output(), mass, truth);
        noise.apply(truth, reading);
        const bool count = k >= 20;
        if (count) legmotion::testing::start_counting_allocations();
        const CommandOutput& c = loop.cycle(reading);
        if (count) {
          const auto n = legmotion::testing::stop_counting_allocations();
          R.alloc += n.total();
          ++R.cycles_counted;
        }
        const ControlLoopTimes& t = loop.times();
        R.est.push_back(t.estimation);
        R.ctrl.push_back(t.controller);
        R.gen_us.push_back(t.generator - c.time_us);
        R.cmd_us.push_back(c.time_us);
        R.total.push_back(t.total);
        ++k;
      }
    }
  };
  Run plain, stab;
  run(false, plain);
  run(true, stab);
  std::vector<double>& est = plain.est;
  std::vector<double>& ctrl = plain.ctrl;
  std::vector<double>& gen_us = plain.gen_us;
  std::vector<double>& cmd_us = plain.cmd_us;
  std::vector<double>& total = plain.total;
  const long alloc = plain.alloc + stab.alloc, cycles_counted = plain.cycles_counted;
  auto js = [](const char* name, const Stats& s, bool comma) {
    std::printf("  \"%s\": {\"median\": %.3f, \"p99\": %.3f, \"max\": %.3f}%s\n", name, s.median, s.p99, s.max,
                comma ? "," : "");
  };
  std::printf("{\n  \"cycles\": %zu,\n  \"allocations\": %ld,\n  \"allocation_cycles\": %ld,\n", total.size(), alloc,
              cycles_counted);
  js("estimation_us", stats(est), true);
  js("controller_us", stats(ctrl), true);
  js("corrected_command_us", stats(cmd_us), true);
  js("generator_step_us", stats(gen_us), true);
  js("cycle_us", stats(total), true);
  std::printf("  \"stabilizer\": {\n    \"cycles\": %zu, \"allocations\": %ld, \"allocation_cycles\": %ld,\n",
              stab.total.size(), stab.alloc, stab.cycles_counted);
  std::printf("  ");
  js("controller_us", stats(stab.ctrl), true);
  std::printf("  ");
  js("corrected_command_us", stats(stab.cmd_us), true);
  std::printf("  ");
  js("cycle_us", stats(stab.total), false);
  std::printf("  }\n}\n");
  return alloc == 0 ? 0 : 1;
}
