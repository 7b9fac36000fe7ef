// Minimum-jerk pursuit of Hoff and Arbib (Algorithm 2), in a numerically stable form.
//
// Algorithm 2 integrates  da/dt = -9 a / T - 36 v / T^2 + 60 (goal - x) / T^3  by explicit Euler;
// its gains grow like 1/T^3 and the step is unstable once T is a few control periods (the
// amplification of a at T = dt is -8). Its right-hand side is the initial jerk of the quintic
// that goes from (x, v, a) to (goal, 0, 0) in T, so the same law is evaluated exactly: the quintic
//   x(t) = x + v t + a t^2 / 2 + c3 t^3 + c4 t^4 + c5 t^5,   e = goal - x,
//   c3 T^3 = (20 e - 12 v T - 3 a T^2) / 2
//   c4 T^4 = (-30 e + 16 v T + 3 a T^2) / 2
//   c5 T^5 = (12 e - 6 v T - a T^2) / 2
// evaluated at t = dt (re-planned every cycle). When T <= dt the state becomes (goal, 0, 0).
#pragma once

namespace legmotion {

/// State of one axis of a minimum-jerk pursuit.
struct HoffArbibState {
  double x = 0.0;  ///< position
  double v = 0.0;  ///< velocity
  double a = 0.0;  ///< acceleration
};

/// Algorithm 2, stable: advances `s` by dt along the quintic from s to (goal, 0, 0) in
/// `t_remain`. Returns exactly (goal, 0, 0) when t_remain <= dt (within 1e-12 dt).
void hoff_arbib_step(double t_remain, double goal, double dt, HoffArbibState& s);

/// Initial jerk of that quintic, the da/dt of Algorithm 2 line 1.
double hoff_arbib_jerk(double t_remain, double goal, const HoffArbibState& s);

/// Bound of |jerk| over the first dt of that quintic (|j0| + |snap0| dt + |crackle| dt^2 / 2),
/// so one step changes the acceleration by at most dt times this.
double hoff_arbib_jerk_bound(double t_remain, double goal, double dt, const HoffArbibState& s);

/// Algorithm 2 exactly as printed (explicit Euler). Unstable as t_remain approaches dt; kept
/// to document and test the difference.
void hoff_arbib_euler_step(double t_remain, double goal, double dt, HoffArbibState& s);

}  // namespace legmotion
