#include "legmotion/swing/hoff_arbib.hpp"

#include <algorithm>
#include <cmath>

namespace legmotion {

namespace {

// Coefficients c3, c4, c5 of the rest-to-goal quintic (see the header).
struct Quintic {
  double c3, c4, c5;
};

Quintic quintic(double T, double goal, const HoffArbibState& s) {
  const double e = goal - s.x;
  const double vT = s.v * T;
  const double aT2 = s.a * T * T;
  const double T3 = T * T * T;
  return {(20.0 * e - 12.0 * vT - 3.0 * aT2) / (2.0 * T3),
          (-30.0 * e + 16.0 * vT + 3.0 * aT2) / (2.0 * T3 * T),
          (12.0 * e - 6.0 * vT - aT2) / (2.0 * T3 * T * T)};
}

}  // namespace

void hoff_arbib_step(double t_remain, double goal, double dt, HoffArbibState& s) {
  if (t_remain <= dt * (1.0 + 1e-12)) {
    s = HoffArbibState{goal, 0.0, 0.0};
    return;
  }
  // Evaluated in normalised time r = dt / T in (0, 1): every term is O(e, vT, aT^2).
  const double T = t_remain;
  const double r = dt / T;
  const double e = goal - s.x;
  const double vT = s.v * T;
  const double aT2 = s.a * T * T;
  const double k3 = 0.5 * (20.0 * e - 12.0 * vT - 3.0 * aT2);
  const double k4 = 0.5 * (-30.0 * e + 16.0 * vT + 3.0 * aT2);
  const double k5 = 0.5 * (12.0 * e - 6.0 * vT - aT2);
  const double r2 = r * r, r3 = r2 * r;
  const double x = s.x + vT * r + 0.5 * aT2 * r2 + (k3 + (k4 + k5 * r) * r) * r3;
  const double v = (vT + aT2 * r + (3.0 * k3 + (4.0 * k4 + 5.0 * k5 * r) * r) * r2) / T;
  const double a = (aT2 + (6.0 * k3 + (12.0 * k4 + 20.0 * k5 * r) * r) * r) / (T * T);
  s = HoffArbibState{x, v, a};
}

double hoff_arbib_jerk(double t_remain, double goal, const HoffArbibState& s) {
  const double T = t_remain;
  return -9.0 * s.a / T - 36.0 * s.v / (T * T) + 60.0 * (goal - s.x) / (T * T * T);
}

double hoff_arbib_jerk_bound(double t_remain, double goal, double dt, const HoffArbibState& s) {
  const double T = std::max(t_remain, dt);
  const Quintic q = quintic(T, goal, s);
  return std::abs(6.0 * q.c3) + std::abs(24.0 * q.c4) * dt + std::abs(60.0 * q.c5) * dt * dt;
}

void hoff_arbib_euler_step(double t_remain, double goal, double dt, HoffArbibState& s) {
  const double jerk = hoff_arbib_jerk(t_remain, goal, s);
  s.a += jerk * dt;
  s.v += s.a * dt;
  s.x += s.v * dt;
}

}  // namespace legmotion
