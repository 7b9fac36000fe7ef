// Time of one constraint-solver cycle (Section III) on a recorded closed-loop motion of hrp2like:
// RobotModel::compute (kinematics, Eq. 1) + LegQp::solve (distances, dampers, assembly of Eq. 7-8,
// EiquadprogFast and the checks), and the same assembled QPs solved by ProxQP dense for comparison.
// The motion: steps of the right foot from half sitting on the left support towards targets that
// cross the left leg (the collision dampers engage), as in tests/cpp/solver/test_leg_qp.cpp.
//
// Usage: bench_leg_qp [source_dir]   (default: the source tree this file was compiled from)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "legmotion/model/robot_model.hpp"
#include "legmotion/solver/leg_qp.hpp"

#ifdef LEGMOTION_HAVE_PROXSUITE
#include <proxsuite/proxqp/dense/dense.hpp>
#endif

#include "fixtures/hrp2like.hpp"  // LEGMOTION_SOURCE_DIR comes from CMake

using namespace legmotion;
using Clock = std::chrono::steady_clock;

namespace {

struct Recorded {
  Vector12 q;
  LegQpInput input;  // kinematics pointer set when replayed
};

double min_jerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
}
double min_jerk_rate(double tau) { return (tau <= 0.0 || tau >= 1.0) ? 0.0 : 30 * tau * tau * (1 - tau) * (1 - tau); }

/// Runs the closed loop (q += qdot dt) and records every cycle's input.
std::vector<Recorded> record(const RobotModel& robot, LegQp& qp, int steps) {
  std::vector<Recorded> out;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-0.2, 0.3), uy(-0.1, 0.12), uyaw(-0.4, 0.4);
  const double dt = qp.settings().control_period, t_ds = 0.1, t_ss = 0.8, t_end = 0.2;
  LegKinematics kin;
  kin.resize(robot.n_spheres());
  for (int step = 0; step < steps; ++step) {
    Vector12 q = robot.config().half_sitting;
    robot.compute(q, Side::Left, kin);
    const Eigen::Isometry3d waist = kin.waist_in_support, start = kin.swing_sole_in_support;
    Eigen::Vector3d goal(ux(rng), uy(rng), 0.0);
    const double yaw = uyaw(rng);
    const int n = static_cast<int>(std::lround((t_ds + t_ss + t_end) / dt));
    for (int c = 0; c < n; ++c) {
      const double t = c * dt, tau = std::clamp((t - t_ds) / t_ss, 0.0, 1.0);
      const double sp = min_jerk(tau), sv = min_jerk_rate(tau) / t_ss;
      LegQpInput in;
      in.kinematics = &kin;
      in.q = q;
      in.waist.pose = waist;
      in.swing_relaxed = t >= t_ds && t < t_ds + t_ss;
      in.single_support_phase = tau;
      in.swing_sole.pose.translation() = (1 - sp) * start.translation() + sp * goal;
      in.swing_sole.pose.translation().z() = 0.05 * 16 * tau * tau * (1 - tau) * (1 - tau);
      in.swing_sole.pose.linear() = Eigen::AngleAxisd(sp * yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      in.swing_sole.velocity.head<3>() = sv * (goal - start.translation());
      in.swing_sole.velocity[2] = in.swing_relaxed ? 0.05 * 32 * tau * (1 - tau) * (1 - 2 * tau) / t_ss : 0.0;
      in.swing_sole.velocity[5] = sv * yaw;
      const LegQpResult& r = qp.solve(in);
      if (in.swing_relaxed) goal.head<2>() -= dt * r.e.head<2>();  // Eq. (10)-(11)
      out.push_back({q, in});
      q += dt * r.qdot;
      robot.compute(q, Side::Left, kin);
    }
  }
  return out;
}

struct Summary {
  double median, p99, max;
};

Summary summarize(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double f) { return v[std::min(v.size() - 1, static_cast<std::size_t>(f * (v.size() - 1)))]; };
  return {at(0.5), at(0.99), v.back()};
}

void print_row(const char* name, const Summary& s) {
  std::printf("| %-46s | %8.2f | %8.2f | %8.2f |\n", name, s.median, s.p99, s.max);
}

}  // namespace

int main() {
  const RobotModel robot(testing::hrp2like_config());
  LegQpSettings settings;
  LegQp qp(robot, settings);
  const std::vector<Recorded> motion = record(robot, qp, 8);

  LegKinematics kin;
  kin.resize(robot.n_spheres());
  const int passes = 5;
  std::vector<double> t_kin, t_qp, t_total;
  std::vector<int> iterations;
  int status[4] = {0, 0, 0, 0};
  for (int pass = 0; pass < passes; ++pass) {
    for (const Recorded& rec : motion) {
      LegQpInput in = rec.input;
      in.kinematics = &kin;
      const auto t0 = Clock::now();
      robot.compute(rec.q, Side::Left, kin);
      const auto t1 = Clock::now();
      const LegQpResult& r = qp.solve(in);
      const auto t2 = Clock::now();
      t_kin.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      t_qp.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
      t_total.push_back(std::chrono::duration<double, std::micro>(t2 - t0).count());
      if (pass == 0) {
        ++status[static_cast<int>(r.status)];
        iterations.push_back(r.iterations);
      }
    }
  }
  std::sort(iterations.begin(), iterations.end());
  std::printf("hrp2like closed loop: %zu cycles x %d passes; QP %d variables, %d equalities, %d inequalities\n",
              motion.size(), passes, qp.n_variables(), qp.n_equalities(), qp.n_inequalities());
  std::printf("status: ok %d, relaxed %d, hold %d, invalid %d; active-set iterations median %d, max %d\n\n",
              status[0], status[1], status[2], status[3], iterations[iterations.size() / 2], iterations.back());
  std::printf("| %-46s | %8s | %8s | %8s |\n", "stage [us]", "median", "p99", "max");
  std::printf("|%s|----------|----------|----------|\n", std::string(48, '-').c_str());
  print_row("RobotModel::compute (kinematics)", summarize(t_kin));
  print_row("LegQp::solve (dampers + assembly + eiquadprog)", summarize(t_qp));
  print_row("kinematics + solve", summarize(t_total));

  // The same cycles with EiquadprogFast taking the 12 equalities itself.
  LegQpSettings full_settings = settings;
  full_settings.eliminate_equalities = false;
  LegQp qp_full(robot, full_settings);
  std::vector<double> t_full;
  for (int pass = 0; pass < passes; ++pass) {
    for (const Recorded& rec : motion) {
      LegQpInput in = rec.input;
      in.kinematics = &kin;
      robot.compute(rec.q, Side::Left, kin);
      const auto t0 = Clock::now();
      qp_full.solve(in);
      const auto t1 = Clock::now();
      t_full.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
  }
  print_row("LegQp::solve, equalities inside eiquadprog", summarize(t_full));

#ifdef LEGMOTION_HAVE_PROXSUITE
  // The same assembled problems (in the original variables) with ProxQP dense, init + solve.
  namespace pq = proxsuite::proxqp;
  const int n = qp.n_variables(), neq = qp.n_equalities(), nin = qp.n_inequalities();
  pq::dense::QP<double> prox(n, neq, nin);
  prox.settings.eps_abs = 1e-6;
  prox.settings.eps_rel = 0.0;
  prox.settings.verbose = false;
  std::vector<double> t_prox, t_eiq;
  double max_diff = 0.0;
  int prox_solved = 0, compared = 0;
  Eigen::VectorXd lower(nin), upper = Eigen::VectorXd::Constant(nin, 1e20);
  for (const Recorded& rec : motion) {
    LegQpInput in = rec.input;
    in.kinematics = &kin;
    robot.compute(rec.q, Side::Left, kin);
    const auto e0 = Clock::now();
    const LegQpResult& r = qp.solve(in);
    const auto e1 = Clock::now();
    t_eiq.push_back(std::chrono::duration<double, std::micro>(e1 - e0).count());
    lower = qp.d().cwiseMax(-1e20);
    const auto t0 = Clock::now();
    prox.init(qp.H(), qp.g(), qp.A(), qp.b(), qp.C(), lower, upper);
    prox.solve();
    const auto t1 = Clock::now();
    t_prox.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (prox.results.info.status == pq::QPSolverOutput::PROXQP_SOLVED) ++prox_solved;
    if (r.status == QpStatus::Ok) {
      ++compared;
      max_diff = std::max(max_diff, (prox.results.x - qp.solution()).lpNorm<Eigen::Infinity>());
    }
  }
  print_row("LegQp::solve, same problems (1 pass)", summarize(t_eiq));
  print_row("ProxQP dense init + solve (eps_abs 1e-6)", summarize(t_prox));
  std::printf("\nProxQP solved %d/%zu; max |x_prox - x_eiquadprog| over %d ok cycles: %.1e\n", prox_solved,
              motion.size(), compared, max_diff);
#else
  std::printf("\n(ProxSuite not found: no comparison)\n");
#endif
  return 0;
}
