// The stable Hoff-Arbib step against the quintic it evaluates and against Algorithm 2 as printed.
#include "legmotion/swing/hoff_arbib.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

using namespace legmotion;

namespace {

// The quintic from (x, v, a) at t = 0 to (goal, 0, 0) at t = T, by solving the 6x6 boundary
// value system (independent of the closed form in the library).
Eigen::Matrix<double, 6, 1> quintic_by_solve(const HoffArbibState& s, double goal, double T) {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> b;
  A(0, 0) = 1;
  A(1, 1) = 1;
  A(2, 2) = 2;
  for (int k = 0; k < 6; ++k) {
    A(3, k) = std::pow(T, k);
    if (k >= 1) A(4, k) = k * std::pow(T, k - 1);
    if (k >= 2) A(5, k) = k * (k - 1) * std::pow(T, k - 2);
  }
  b << s.x, s.v, s.a, goal, 0, 0;
  return A.fullPivLu().solve(b);
}

HoffArbibState eval(const Eigen::Matrix<double, 6, 1>& c, double t) {
  HoffArbibState s;
  for (int k = 0; k < 6; ++k) {
    s.x += c[k] * std::pow(t, k);
    if (k >= 1) s.v += k * c[k] * std::pow(t, k - 1);
    if (k >= 2) s.a += k * (k - 1) * c[k] * std::pow(t, k - 2);
  }
  return s;
}

}  // namespace

TEST(HoffArbib, StepEvaluatesTheQuinticAndReplanningFollowsIt) {
  // The quintic through the current state to rest is unique, so re-planning it every cycle from
  // its own state over the remaining time stays on it and ends exactly at the goal.
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double dt = 0.005;
  for (int trial = 0; trial < 100; ++trial) {
    const HoffArbibState s0{u(rng), u(rng), 10 * u(rng)};
    const double goal = u(rng);
    const int n = 2 + trial;  // T = n dt
    const auto c = quintic_by_solve(s0, goal, n * dt);
    HoffArbibState s = s0;
    for (int k = 1; k <= n; ++k) {
      hoff_arbib_step((n - k + 1) * dt, goal, dt, s);
      const HoffArbibState ref = eval(c, k * dt);
      EXPECT_NEAR(s.x, ref.x, 1e-9);
      EXPECT_NEAR(s.v, ref.v, 1e-7);
      EXPECT_NEAR(s.a, ref.a, 1e-5 * (1 + std::abs(ref.a)));
    }
    EXPECT_EQ(s.x, goal);
    EXPECT_EQ(s.v, 0.0);
    EXPECT_EQ(s.a, 0.0);
  }
}

TEST(HoffArbib, InitialJerkIsAlgorithm2Line1) {
  // d a / d t at t = 0 of the evaluated quintic equals Algorithm 2's jerk: the same law.
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const HoffArbibState s0{u(rng), u(rng), 5 * u(rng)};
    const double goal = u(rng), T = 0.1 + std::abs(u(rng));
    const double j0 = hoff_arbib_jerk(T, goal, s0);
    for (double h : {1e-4, 1e-5}) {
      HoffArbibState s = s0;
      hoff_arbib_step(T, goal, h, s);
      // (a(h) - a(0)) / h = j0 + snap h / 2 + O(h^2): the error shrinks linearly with h.
      EXPECT_NEAR((s.a - s0.a) / h, j0, 2e4 * h * (1 + std::abs(j0)));
    }
  }
}

TEST(HoffArbib, OneStepChangesAccelerationWithinTheJerkBound) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double dt = 0.005;
  for (int trial = 0; trial < 1000; ++trial) {
    const HoffArbibState s0{u(rng), u(rng), 20 * u(rng)};
    const double goal = u(rng);
    const double T = dt * (2 + trial % 100);
    HoffArbibState s = s0;
    hoff_arbib_step(T, goal, dt, s);
    EXPECT_LE(std::abs(s.a - s0.a), hoff_arbib_jerk_bound(T, goal, dt, s0) * dt * (1 + 1e-12));
    // |dv| <= dt max|a| on the step, max|a| <= |a0| + bound dt.
    EXPECT_LE(std::abs(s.v - s0.v), dt * (std::abs(s0.a) + hoff_arbib_jerk_bound(T, goal, dt, s0) * dt) + 1e-15);
  }
}

TEST(HoffArbib, LiteralEulerBlowsUpForALateLandingChangeStableFormDoesNot) {
  // A 1 mm landing change 15 ms (3 periods) before touch-down, the foot at rest on the old goal.
  const double dt = 0.005, change = 0.001;
  HoffArbibState euler, stable;
  double euler_a_max = 0, stable_a_max = 0;
  for (int k = 3; k >= 1; --k) {
    hoff_arbib_euler_step(k * dt, change, dt, euler);
    hoff_arbib_step(k * dt, change, dt, stable);
    euler_a_max = std::max(euler_a_max, std::abs(euler.a));
    stable_a_max = std::max(stable_a_max, std::abs(stable.a));
  }
  std::printf("1 mm at 15 ms: Euler |a|max %.3g m/s^2, final error %.3g m, final v %.3g m/s; "
              "stable |a|max %.3g m/s^2, final error %g m\n",
              euler_a_max, std::abs(euler.x - change), euler.v, stable_a_max,
              std::abs(stable.x - change));
  // Stable: exactly at the goal at rest; its samples lie on the rest-to-rest minimum-jerk
  // profile, whose peak acceleration is (10 / sqrt(3)) e / T^2.
  EXPECT_EQ(stable.x, change);
  EXPECT_EQ(stable.v, 0.0);
  EXPECT_EQ(stable.a, 0.0);
  EXPECT_LE(stable_a_max, 10.0 / std::sqrt(3.0) * change / (0.015 * 0.015) * (1 + 1e-9));
  // Literal: the per-step gain on a is -8 at T = dt; it ends metres off with 1e5 m/s^2.
  EXPECT_GT(std::abs(euler.x - change), 10 * change);
  EXPECT_GT(euler_a_max, 1000.0);
}

TEST(HoffArbib, LiteralEulerAgreesWhenTheHorizonIsLong) {
  // Far from touch-down (T >> dt) the literal form is a consistent discretisation of the same
  // law: one step differs by O(dt^2) in acceleration.
  const double dt = 0.005, T = 0.5;
  const HoffArbibState s0{0.0, 0.3, 1.0};
  HoffArbibState a = s0, b = s0;
  hoff_arbib_euler_step(T, 0.2, dt, a);
  hoff_arbib_step(T, 0.2, dt, b);
  EXPECT_NEAR(a.a, b.a, 0.05 * std::abs(b.a - s0.a) + 1e-3);
}
