// Eq. (7)-(9), (12) assembled and solved: optimality (KKT) on synthetic problems, the meaning of
// e and of the stiffness, the fallback chain on infeasible and invalid inputs, allocation-free
// solve(), and closed-loop properties on the hrp2like robot (collision distances, joint limits).
#define EIGEN_RUNTIME_NO_MALLOC
#include "legmotion/solver/leg_qp.hpp"

#include <gtest/gtest.h>

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/hrp2like.hpp"
#include "legmotion/model/robot_model.hpp"

using namespace legmotion;
using legmotion::testing::AllocationCount;
using legmotion::testing::ScopedAllocationCount;

namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;

struct Kkt {
  double stationarity = 0, equality = 0, inequality = 0, dual = 0, complementarity = 0;
  double max() const { return std::max({stationarity, equality, inequality, dual, complementarity}); }
};

/// KKT residuals of the last accepted solve of Eq. (7), relative to the size of the terms
/// (H's entries reach 1e5): H x + g - A'l - C'mu = 0, A x = b, C x >= d, mu >= 0, mu_i (C x - d)_i = 0.
Kkt kkt(const LegQp& qp) {
  const Eigen::VectorXd& x = qp.solution();
  const Eigen::VectorXd& l = qp.equality_multipliers();
  const Eigen::VectorXd& mu = qp.inequality_multipliers();
  const Eigen::VectorXd Hx = qp.H() * x, Al = qp.A().transpose() * l, Cm = qp.C().transpose() * mu;
  const double scale = 1.0 + std::max({Hx.lpNorm<Eigen::Infinity>(), Al.lpNorm<Eigen::Infinity>(),
                                       Cm.lpNorm<Eigen::Infinity>()});
  Kkt k;
  k.stationarity = (Hx + qp.g() - Al - Cm).lpNorm<Eigen::Infinity>() / scale;
  k.equality = (qp.A() * x - qp.b()).lpNorm<Eigen::Infinity>() / (1.0 + qp.b().lpNorm<Eigen::Infinity>());
  const Eigen::VectorXd slack = qp.C() * x - qp.d();
  for (int i = 0; i < slack.size(); ++i) {
    const bool inactive_row = qp.d()[i] <= -0.5 * kInactiveBound;
    k.inequality = std::max(k.inequality, -slack[i]);
    k.dual = std::max(k.dual, -mu[i]);
    if (inactive_row) {
      EXPECT_EQ(mu[i], 0.0) << "row " << i << " has no bound but a multiplier";
    } else {
      k.complementarity = std::max(k.complementarity, std::abs(mu[i] * slack[i]) / (1.0 + std::abs(qp.d()[i])));
    }
  }
  return k;
}

Eigen::Matrix3d small_rotation(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  const Eigen::Vector3d w(n(rng), n(rng), n(rng));
  return Eigen::AngleAxisd(w.norm(), w.norm() > 0 ? w.normalized() : Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

/// A synthetic problem: random Jacobians, ten spheres (five per leg, 25 pairs), random posture.
struct Synthetic {
  LegQpModel model;
  LegKinematics kin;
  LegQpInput in;

  Synthetic() {
    model.lower_limits.setConstant(-1.0);
    model.upper_limits.setConstant(1.0);
    model.velocity_limits.setConstant(5.0);
    model.sphere_radii.assign(10, 0.05);
    for (int a = 0; a < 5; ++a)
      for (int b = 5; b < 10; ++b) model.collision_pairs.emplace_back(a, b);
    kin.resize(10);
    in.kinematics = &kin;
  }

  void randomize(std::mt19937& rng, bool relaxed, double target_scale = 1e-3) {
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    // Task Jacobian [J_waist; J_foot] = U diag(s) V' with singular values in [0.2, 1] (a leg's
    // lever arms), so that double support, where it alone fixes qdot, is mostly feasible.
    Eigen::Matrix<double, 12, 12> G1, G2;
    for (int i = 0; i < 144; ++i) {
      G1(i) = n(rng);
      G2(i) = n(rng);
    }
    const Eigen::Matrix<double, 12, 12> U = Eigen::HouseholderQR<Eigen::Matrix<double, 12, 12>>(G1).householderQ();
    const Eigen::Matrix<double, 12, 12> V = Eigen::HouseholderQR<Eigen::Matrix<double, 12, 12>>(G2).householderQ();
    Vector12 sv;
    for (int i = 0; i < 12; ++i) sv[i] = 0.6 + 0.4 * u(rng);
    const Eigen::Matrix<double, 12, 12> J = U * sv.asDiagonal() * V.transpose();
    kin.waist_jacobian = J.topRows<6>();
    kin.swing_sole_jacobian = J.bottomRows<6>();
    for (int i = 0; i < kin.sphere_jacobians.size(); ++i) kin.sphere_jacobians(i) = 0.3 * n(rng);
    for (int s = 0; s < 10; ++s) {
      const double side = s < 5 ? 0.12 : -0.12;
      kin.sphere_centers.col(s) = Eigen::Vector3d(0.1 * u(rng), side + 0.1 * u(rng), 0.1 * (s % 5) + 0.05 * u(rng));
    }
    kin.waist_in_support = Eigen::Isometry3d::Identity();
    kin.waist_in_support.linear() = small_rotation(rng, 0.2);
    kin.waist_in_support.translation() = Eigen::Vector3d(0.02 * u(rng), 0.1 + 0.02 * u(rng), 0.65);
    kin.swing_sole_in_support = Eigen::Isometry3d::Identity();
    kin.swing_sole_in_support.linear() = small_rotation(rng, 0.2);
    kin.swing_sole_in_support.translation() = Eigen::Vector3d(0.2 * u(rng), 0.2 + 0.05 * u(rng), 0.05 * (1 + u(rng)));
    for (int j = 0; j < kLegDofs; ++j) in.q[j] = 0.97 * u(rng);
    for (TaskReference* ref : {&in.waist, &in.swing_sole}) {
      const Eigen::Isometry3d& cur = ref == &in.waist ? kin.waist_in_support : kin.swing_sole_in_support;
      ref->pose = cur;
      ref->pose.linear() = small_rotation(rng, target_scale) * cur.linear();
      ref->pose.translation() += target_scale * Eigen::Vector3d(n(rng), n(rng), n(rng));
      for (int i = 0; i < 6; ++i) ref->velocity[i] = 0.05 * n(rng);
    }
    in.swing_relaxed = relaxed;
    in.single_support_phase = 0.5 * (1 + u(rng));
  }
};

LegQpSettings settings_with(bool soft_waist) {
  LegQpSettings s;
  s.soft_waist_height = soft_waist;
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
TEST(LegQp, Dimensions) {
  Synthetic syn;
  const LegQp qp(syn.model, settings_with(false));
  EXPECT_EQ(qp.n_variables(), 14);
  EXPECT_EQ(qp.n_relaxed(), 2);
  EXPECT_EQ(qp.n_equalities(), 12);
  EXPECT_EQ(qp.n_joint_rows(), 24);
  EXPECT_EQ(qp.n_collision_rows(), 25);
  EXPECT_EQ(qp.n_inequalities(), 49);
  EXPECT_EQ(qp.H().rows(), 14);
  EXPECT_EQ(qp.A().rows(), 12);
  EXPECT_EQ(qp.A().cols(), 14);
  EXPECT_EQ(qp.C().rows(), 49);
  EXPECT_EQ(qp.C().cols(), 14);
  const LegQp qp3(syn.model, settings_with(true));
  EXPECT_EQ(qp3.n_variables(), 15);
  EXPECT_EQ(qp3.n_relaxed(), 3);
  EXPECT_EQ(qp3.C().cols(), 15);
}

TEST(LegQp, StatusNames) {
  EXPECT_STREQ(to_string(QpStatus::Ok), "ok");
  EXPECT_STREQ(to_string(QpStatus::RelaxedTasks), "relaxed");
  EXPECT_STREQ(to_string(QpStatus::HoldStill), "hold");
  EXPECT_STREQ(to_string(QpStatus::InvalidInput), "invalid");
}

// Optimality of every accepted solution on random problems: KKT residuals < 1e-8.
TEST(LegQp, KktResidualsOnRandomProblems) {
  std::mt19937 rng(7);
  for (const bool soft : {false, true}) {
    Synthetic syn;
    LegQp qp(syn.model, settings_with(soft));
    int ok = 0, with_active_inequality = 0, trials = 400;
    for (int t = 0; t < trials; ++t) {
      syn.randomize(rng, t % 3 != 0);
      const LegQpResult& r = qp.solve(syn.in);
      ASSERT_TRUE(r.qdot.allFinite());
      if (r.status != QpStatus::Ok) continue;
      ++ok;
      const Kkt k = kkt(qp);
      EXPECT_LT(k.max(), 1e-8) << "trial " << t << ": stat " << k.stationarity << " eq " << k.equality << " in "
                               << k.inequality << " dual " << k.dual << " compl " << k.complementarity;
      with_active_inequality += r.active_set_size > 12;
      EXPECT_EQ(r.solver_status, 0);
      EXPECT_LE(r.equality_residual, 1e-9 * (1 + qp.b().lpNorm<Eigen::Infinity>()));
      EXPECT_LE(r.inequality_violation, 1e-9);
    }
    EXPECT_GT(ok, trials / 2);
    EXPECT_GT(with_active_inequality, ok / 4);  // the inequalities do matter in these problems
  }
}

// The yaw relaxations (Sec. VII): with them active the problem is Eq. (7) with one or two more
// relaxed rows, solved to the same KKT accuracy; e_psi and e_yaw mean what they say, the QP's
// size never changes, and WhenInfeasible solves the hard problem first (the same x wherever
// it is feasible) and relaxes only when it has no solution.
TEST(LegQp, YawRelaxationKktAndMeaning) {
  std::mt19937 rng(9);
  for (const WaistYawRelaxation mode :
       {WaistYawRelaxation::DoubleSupport, WaistYawRelaxation::Always, WaistYawRelaxation::WhenInfeasible}) {
    Synthetic syn;
    LegQpSettings s = settings_with(true);
    s.waist_yaw_relaxation = mode;
    LegQp qp(syn.model, s), hard(syn.model, settings_with(true));
    EXPECT_EQ(qp.n_relaxed(), mode == WaistYawRelaxation::DoubleSupport ? 4 : 5);
    int rescued = 0, relaxed_rows = 0;
    for (int t = 0; t < 300; ++t) {
      syn.randomize(rng, t % 2 == 0);
      if (t % 3 == 0) syn.in.waist.pose.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * syn.in.waist.pose.linear();
      const LegQpResult h = hard.solve(syn.in);
      const LegQpResult& r = qp.solve(syn.in);
      ASSERT_EQ(qp.n_variables(), 12 + qp.n_relaxed());
      if (r.status != QpStatus::Ok) continue;
      // Turns of 0.3 rad ask |b| ~ 30 rad/s of the yaw rows and W_psi = 1e5: the multipliers are
      // large, and complementarity (mu times slack, not normalised by mu) scales with them.
      const Kkt k = kkt(qp);
      EXPECT_LT(std::max({k.stationarity, k.equality, k.inequality, k.dual}), 1e-8) << to_string(mode) << " trial " << t;
      EXPECT_LT(k.complementarity, 1e-6) << to_string(mode) << " trial " << t;
      if (r.yaw_relaxed) {
        ++relaxed_rows;
        EXPECT_NEAR(r.e_yaw, qp.b()[5] - qp.A().row(5).head<12>().dot(r.qdot), 1e-9);
        if (syn.in.swing_relaxed && mode != WaistYawRelaxation::DoubleSupport)
          EXPECT_NEAR(r.e_swing_yaw, qp.b()[11] - qp.A().row(11).head<12>().dot(r.qdot), 1e-9);
        else
          EXPECT_EQ(r.e_swing_yaw, 0.0);
      } else {
        EXPECT_EQ(r.e_yaw, 0.0);
        EXPECT_EQ(r.e_swing_yaw, 0.0);
      }
      if (mode == WaistYawRelaxation::WhenInfeasible) {
        if (h.status == QpStatus::Ok) {
          EXPECT_FALSE(r.yaw_relaxed);
          EXPECT_LT((r.qdot - h.qdot).lpNorm<Eigen::Infinity>(), 1e-12);
        } else {
          EXPECT_TRUE(r.yaw_relaxed);
          ++rescued;
        }
      }
      if (mode == WaistYawRelaxation::DoubleSupport) EXPECT_EQ(r.yaw_relaxed, !syn.in.swing_relaxed);
    }
    EXPECT_GT(relaxed_rows, 0) << to_string(mode);
    if (mode == WaistYawRelaxation::WhenInfeasible) EXPECT_GT(rescued, 0);
  }
  EXPECT_STREQ(to_string(WaistYawRelaxation::WhenInfeasible), "when_infeasible");
}

// e = x' - J qdot on the relaxed rows; in double support e = 0 and both soles follow exactly.
TEST(LegQp, RelaxationMeaning) {
  std::mt19937 rng(8);
  Synthetic syn;
  LegQp qp(syn.model, settings_with(true));
  int checked_single = 0, checked_double = 0;
  for (int t = 0; t < 300; ++t) {
    const bool relaxed = t % 2 == 0;
    syn.randomize(rng, relaxed);
    const LegQpResult& r = qp.solve(syn.in);
    if (r.status != QpStatus::Ok) continue;
    const Vector6 foot = syn.kin.swing_sole_jacobian * r.qdot, waist = syn.kin.waist_jacobian * r.qdot;
    const Vector6 foot_req = qp.swing_sole_velocity_required(), waist_req = qp.waist_velocity_required();
    const double tol = 1e-9 * (1 + qp.b().lpNorm<Eigen::Infinity>());
    EXPECT_NEAR(r.e[2], waist_req[2] - waist[2], tol);
    EXPECT_NEAR(r.e[2], qp.solution()[14], tol);
    for (int i : {0, 1, 3, 4, 5}) EXPECT_NEAR(waist[i], waist_req[i], tol);
    for (int i = 2; i < 6; ++i) EXPECT_NEAR(foot[i], foot_req[i], tol);
    if (relaxed) {
      ++checked_single;
      EXPECT_NEAR(r.e[0], foot_req[0] - foot[0], tol);
      EXPECT_NEAR(r.e[1], foot_req[1] - foot[1], tol);
      EXPECT_NEAR(r.e[0], qp.solution()[12], tol);
      EXPECT_EQ(r.stiffness, qp.stiffness_schedule().weight(syn.in.single_support_phase));
      EXPECT_EQ(qp.H()(12, 12), r.stiffness);
      EXPECT_EQ(qp.A()(6, 12), 1.0);
    } else {
      ++checked_double;
      EXPECT_EQ(r.e[0], 0.0);
      EXPECT_EQ(r.e[1], 0.0);
      EXPECT_NEAR(foot[0], foot_req[0], tol);
      EXPECT_NEAR(foot[1], foot_req[1], tol);
      EXPECT_EQ(qp.A().block(6, 12, 6, 2).norm(), 0.0);
      EXPECT_NEAR(qp.solution()[12], 0.0, 1e-12);
      EXPECT_NEAR(qp.solution()[13], 0.0, 1e-12);
    }
    EXPECT_EQ(qp.H()(14, 14), 1.0);  // waist_height_weight
    EXPECT_EQ(qp.A()(2, 14), 1.0);
  }
  EXPECT_GT(checked_single, 50);
  EXPECT_GT(checked_double, 50);
}

// For min f(x) + W g(x) over a fixed convex set, g at the minimiser is non-increasing in W:
// a softer swing foot (middle of single support) deviates at least as much as a stiff one.
TEST(LegQp, DeviationShrinksAsStiffnessGrows) {
  std::mt19937 rng(9);
  Synthetic syn;
  LegQp qp(syn.model, settings_with(false));
  int compared = 0;
  for (int t = 0; t < 100; ++t) {
    syn.randomize(rng, true);
    double prev_e = -1.0, prev_w = 0.0;
    bool all_ok = true;
    for (double phase = 0.5; phase >= 0.0; phase -= 0.025) {  // W_e grows from 1e3 to 1e5
      syn.in.single_support_phase = phase;
      const LegQpResult& r = qp.solve(syn.in);
      if (r.status != QpStatus::Ok) {
        all_ok = false;
        break;
      }
      const double e2 = r.e.head<2>().squaredNorm();
      if (prev_e >= 0.0 && r.stiffness > prev_w) {
        EXPECT_LE(e2, prev_e * (1 + 1e-6) + 1e-16) << phase;
      }
      prev_e = e2;
      prev_w = r.stiffness;
    }
    compared += all_ok;
  }
  EXPECT_GT(compared, 30);
}

// A pair beyond d_i is present with bound -kInactiveBound and changes nothing: the solution equals
// that of the problem without collision avoidance; its multiplier is zero.
TEST(LegQp, InactivePairsChangeNothing) {
  std::mt19937 rng(10);
  Synthetic syn;
  LegQpSettings with = settings_with(false), without = with;
  without.collision_avoidance = false;
  LegQp qp_with(syn.model, with), qp_without(syn.model, without);
  int compared = 0;
  for (int t = 0; t < 100; ++t) {
    syn.randomize(rng, true);
    for (int s = 5; s < 10; ++s) syn.kin.sphere_centers(1, s) -= 0.5;  // every pair beyond d_i
    const LegQpResult& a = qp_with.solve(syn.in);
    const LegQpResult& b = qp_without.solve(syn.in);
    ASSERT_GT(a.min_distance, with.interaction_distance);
    for (int p = 0; p < 25; ++p) {
      EXPECT_EQ(qp_with.d()[24 + p], -kInactiveBound);
      EXPECT_FALSE(qp_with.pair_active()[p]);
    }
    if (a.status != QpStatus::Ok) continue;
    ++compared;
    ASSERT_EQ(b.status, QpStatus::Ok);
    EXPECT_LT((a.qdot - b.qdot).lpNorm<Eigen::Infinity>(), 1e-10);
    EXPECT_EQ(qp_with.inequality_multipliers().tail(25).norm(), 0.0);
  }
  EXPECT_GT(compared, 50);
}

// A swing foot pushed towards the other leg: the damper row becomes active and holds.
TEST(LegQp, ActiveDamperIsRespected) {
  std::mt19937 rng(11);
  Synthetic syn;
  LegQp qp(syn.model, settings_with(false));
  int active = 0;
  for (int t = 0; t < 200; ++t) {
    syn.randomize(rng, true);
    const LegQpResult& r = qp.solve(syn.in);
    if (r.status != QpStatus::Ok) continue;
    for (int p = 0; p < 25; ++p) {
      if (!qp.pair_active()[p]) continue;
      const double rate = qp.C().row(24 + p).dot(qp.solution());
      EXPECT_GE(rate, qp.d()[24 + p] - 1e-9);
      if (qp.inequality_multipliers()[24 + p] > 0) {
        ++active;
        EXPECT_NEAR(rate, qp.d()[24 + p], 1e-9);
      }
    }
  }
  EXPECT_GT(active, 20);
}

TEST(LegQp, RequiredVelocityCorrectsPoseErrors) {
  Synthetic syn;
  LegQpSettings s = settings_with(false);
  LegQp qp(syn.model, s);
  std::mt19937 rng(12);
  syn.randomize(rng, true);
  syn.kin.waist_in_support = Eigen::Isometry3d::Identity();
  syn.in.waist.pose = Eigen::Isometry3d::Identity();
  syn.in.waist.pose.translation() = Eigen::Vector3d(0.001, -0.002, 0.003);
  syn.in.waist.pose.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  syn.in.waist.velocity << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  // A current rotation and a reference rotation about different axes: log(R_ref R^T) is the
  // rotation, expressed in the support frame, that takes the current orientation to the reference.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  syn.kin.swing_sole_in_support.linear() = R;
  const Eigen::Vector3d w(0.02, -0.01, 0.03);
  syn.in.swing_sole.pose = syn.kin.swing_sole_in_support;
  syn.in.swing_sole.pose.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * R;
  syn.in.swing_sole.velocity.setZero();
  qp.solve(syn.in);
  const Vector6 vw = qp.waist_velocity_required();
  const double K = s.task_gain;
  EXPECT_NEAR(vw[0], 0.1 + K * 0.001, 1e-12);
  EXPECT_NEAR(vw[1], 0.2 - K * 0.002, 1e-12);
  EXPECT_NEAR(vw[2], 0.3 + K * 0.003, 1e-12);
  EXPECT_NEAR(vw[3], 0.4, 1e-12);
  EXPECT_NEAR(vw[4], 0.5, 1e-12);
  EXPECT_NEAR(vw[5], 0.6 + K * 0.01, 1e-12);
  const Vector6 vf = qp.swing_sole_velocity_required();
  EXPECT_LT((vf.tail<3>() - K * w).norm(), 1e-12);
  EXPECT_LT(vf.head<3>().norm(), 1e-12);
}

// ---- Infeasible and degenerate inputs: typed status, finite output, the fallback.
TEST(LegQp, JointFarPastItsLimitHoldsStill) {
  std::mt19937 rng(13);
  Synthetic syn;
  LegQp qp(syn.model, settings_with(false));
  syn.randomize(rng, true);
  syn.in.q[3] = syn.model.upper_limits[3] + 0.6;  // the damper demands a return faster than 5 rad/s
  ASSERT_GT(qp.solve(syn.in).status == QpStatus::HoldStill, 0);
  const LegQpResult& r = qp.result();
  EXPECT_NE(r.solver_status, 0);
  EXPECT_NE(r.fallback_solver_status, -1);
  EXPECT_TRUE(r.qdot.isZero(0.0));
  EXPECT_TRUE(r.e.isZero(0.0));
  EXPECT_GT(qp.joint_lower_bounds()[3], qp.joint_upper_bounds()[3]);
  EXPECT_TRUE(std::isfinite(r.equality_residual));
  EXPECT_TRUE(std::isfinite(r.inequality_violation));
}

// Sphere 1 is overlapped by spheres 0 and 2 which move rigidly together and sit on either side:
// separating from one approaches the other, and both demand separation: no qdot satisfies both.
TEST(LegQp, ContradictoryCollisionRowsHoldStill) {
  LegQpModel model;
  model.sphere_radii.assign(3, 0.05);
  model.collision_pairs = {{0, 1}, {2, 1}};
  std::mt19937 rng(14);
  Synthetic syn;
  syn.randomize(rng, true);
  LegKinematics kin = syn.kin;
  kin.resize(3);
  kin.sphere_centers.col(0) = Eigen::Vector3d(0, 0.09, 0);
  kin.sphere_centers.col(1) = Eigen::Vector3d(0, 0, 0);
  kin.sphere_centers.col(2) = Eigen::Vector3d(0, -0.09, 0);
  std::normal_distribution<double> n(0.0, 0.3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 12; ++j) kin.sphere_jacobians(i, j) = kin.sphere_jacobians(6 + i, j) = n(rng);
  for (int i = 3; i < 6; ++i)
    for (int j = 0; j < 12; ++j) kin.sphere_jacobians(i, j) = n(rng);
  LegQpInput in = syn.in;
  in.kinematics = &kin;
  LegQp qp(model, settings_with(false));
  const LegQpResult& r = qp.solve(in);
  EXPECT_EQ(r.status, QpStatus::HoldStill);
  EXPECT_TRUE(r.qdot.isZero(0.0));
  EXPECT_NEAR(r.min_distance, -0.01, 1e-12);
  EXPECT_GT(qp.d()[24], 0.0);
  EXPECT_GT(qp.d()[25], 0.0);
}

/// KKT of fallback 1 at the returned x: H_f x + g_f - A_f' lambda_f - C' mu = 0, mu >= 0,
/// complementarity, A_f x = b_f (the sole rows hard), C x >= d; the waist rows carry no
/// multiplier.
void expect_fallback_kkt(const LegQp& qp, const LegQpResult& r) {
  const Eigen::VectorXd& x = qp.solution();
  const Eigen::VectorXd& lam = qp.equality_multipliers();
  const Eigen::VectorXd& mu = qp.inequality_multipliers();
  const Eigen::VectorXd grad = qp.fallback_H() * x + qp.fallback_g();
  const Eigen::VectorXd stat = grad - qp.A().transpose() * lam - qp.C().transpose() * mu;
  EXPECT_LT(stat.lpNorm<Eigen::Infinity>(), 1e-8 * (1 + grad.lpNorm<Eigen::Infinity>()));
  EXPECT_TRUE(lam.head<6>().isZero(0.0));
  EXPECT_GE(mu.minCoeff(), -1e-12);
  const Eigen::VectorXd slack = qp.C() * x - qp.d();
  EXPECT_GE(slack.minCoeff(), -1e-9);
  for (int i = 0; i < slack.size(); ++i)
    if (mu[i] > 1e-8) EXPECT_LT(std::abs(slack[i]), 1e-8 * (1 + std::abs(qp.d()[i])));
  const Eigen::VectorXd sole = qp.A().bottomRows<6>() * x - qp.fallback_sole_target();
  EXPECT_LT(sole.lpNorm<Eigen::Infinity>(), 1e-9 * (1 + qp.fallback_sole_target().lpNorm<Eigen::Infinity>()));
  EXPECT_TRUE(r.status == QpStatus::RelaxedTasks && (r.fallback_stage == 1 || r.fallback_stage == 2));
}

// A waist target far out of reach in double support: the 12 equalities cannot hold within the
// velocity limits. Fallback 1 moves the waist towards it under every inequality while the held
// sole keeps exactly the required velocity of its pose correction (the sole rows stay hard).
TEST(LegQp, WaistOutOfReachRelaxesTheWaistOnly) {
  std::mt19937 rng(15);
  Synthetic syn;
  LegQp qp(syn.model, settings_with(false));
  int relaxed = 0;
  for (int t = 0; t < 50; ++t) {
    syn.randomize(rng, t % 2 == 0);
    syn.in.q.setZero();
    syn.in.waist.pose.translation() += Eigen::Vector3d(5.0, -3.0, 1.0);
    const LegQpResult& r = qp.solve(syn.in);
    ASSERT_TRUE(r.qdot.allFinite());
    ASSERT_NE(r.status, QpStatus::Ok);
    ASSERT_NE(r.status, QpStatus::InvalidInput);
    if (r.status != QpStatus::RelaxedTasks) continue;
    ++relaxed;
    EXPECT_EQ(r.fallback_stage, 1);
    EXPECT_LE(r.inequality_violation, 1e-9);
    EXPECT_LE(r.qdot.cwiseAbs().maxCoeff(), 5.0 + 1e-9);
    // The sole rows as asked (b_f); only the waist rows have a residual, smaller than holding still.
    EXPECT_TRUE((qp.fallback_sole_target() - qp.b().tail<6>()).isZero(0.0));
    const Eigen::VectorXd res = qp.A() * qp.solution() - qp.b();
    EXPECT_LT(res.tail<6>().lpNorm<Eigen::Infinity>(), 1e-9 * (1 + qp.b().tail<6>().lpNorm<Eigen::Infinity>()));
    EXPECT_LT(res.head<6>().norm(), qp.b().head<6>().norm());
    expect_fallback_kkt(qp, r);
  }
  EXPECT_GT(relaxed, 40);
}

// A sole target far out of reach (the sole rows themselves infeasible): the fallback never
// trades the sole for the waist. Stage 1 (b_f) is infeasible, stage 2 holds the sole at its
// current pose (A_f x = 0), which is feasible whenever qdot = 0 is.
TEST(LegQp, SoleOutOfReachHoldsTheSoleWhereItIs) {
  std::mt19937 rng(15);
  Synthetic syn;
  LegQp qp(syn.model, settings_with(false));
  int stage2 = 0;
  for (int t = 0; t < 50; ++t) {
    syn.randomize(rng, t % 2 == 0);
    syn.in.q.setZero();
    syn.in.swing_sole.pose.translation() += Eigen::Vector3d(0.0, 0.0, 5.0);
    const LegQpResult& r = qp.solve(syn.in);
    ASSERT_TRUE(r.qdot.allFinite());
    ASSERT_EQ(r.status, QpStatus::RelaxedTasks);  // qdot = 0 is feasible at q = 0
    ASSERT_EQ(r.fallback_stage, 2);
    ++stage2;
    EXPECT_TRUE(qp.fallback_sole_target().isZero(0.0));
    const Eigen::VectorXd sole_velocity = qp.A().bottomRows<6>() * qp.solution();
    EXPECT_LT(sole_velocity.lpNorm<Eigen::Infinity>(), 1e-9);
    expect_fallback_kkt(qp, r);
  }
  EXPECT_EQ(stage2, 50);
}

TEST(LegQp, NonFiniteInputsAreInvalid) {
  std::mt19937 rng(16);
  Synthetic syn;
  LegQp qp(syn.model, settings_with(true));
  const double nan = std::nan("");
  using Mutator = void (*)(Synthetic&, double);
  const Mutator mutators[] = {
      [](Synthetic& s, double v) { s.in.waist.pose.translation()[2] = v; },
      [](Synthetic& s, double v) { s.in.swing_sole.velocity[4] = v; },
      [](Synthetic& s, double v) { s.in.swing_sole.pose.linear()(1, 1) = v; },
      [](Synthetic& s, double v) { s.in.q[7] = v; },
      [](Synthetic& s, double v) { s.in.single_support_phase = v; },
      [](Synthetic& s, double v) { s.kin.waist_jacobian(3, 5) = v; },
      [](Synthetic& s, double v) { s.kin.sphere_centers(2, 4) = v; },
      [](Synthetic& s, double v) { s.kin.sphere_jacobians(7, 11) = v; },
      [](Synthetic& s, double v) { s.kin.swing_sole_in_support.translation()[0] = v; },
  };
  for (const Mutator mutate : mutators) {
    for (const double bad : {nan, std::numeric_limits<double>::infinity()}) {
      syn.randomize(rng, true);
      mutate(syn, bad);
      const LegQpResult& r = qp.solve(syn.in);
      EXPECT_EQ(r.status, QpStatus::InvalidInput);
      EXPECT_TRUE(r.qdot.isZero(0.0));
      EXPECT_TRUE(r.e.isZero(0.0));
      EXPECT_TRUE(qp.solution().allFinite());
    }
  }
  LegQpInput none = syn.in;
  none.kinematics = nullptr;
  EXPECT_EQ(qp.solve(none).status, QpStatus::InvalidInput);
  LegKinematics wrong;
  wrong.resize(4);
  none.kinematics = &wrong;
  EXPECT_EQ(qp.solve(none).status, QpStatus::InvalidInput);
  // Nothing sticks: the next valid input solves normally.
  int ok = 0;
  for (int t = 0; t < 20; ++t) {
    syn.randomize(rng, true);
    ok += qp.solve(syn.in).status == QpStatus::Ok;
  }
  EXPECT_GT(ok, 10);
}

TEST(LegQp, CoincidentSphereCentresStayFinite) {
  std::mt19937 rng(17);
  Synthetic syn;
  LegQp qp(syn.model, settings_with(false));
  syn.randomize(rng, true);
  syn.kin.sphere_centers.col(7) = syn.kin.sphere_centers.col(2);
  const LegQpResult& r = qp.solve(syn.in);
  EXPECT_NE(r.status, QpStatus::InvalidInput);
  EXPECT_TRUE(r.qdot.allFinite());
  EXPECT_TRUE(qp.C().allFinite());
  EXPECT_TRUE(qp.d().allFinite());
  EXPECT_NEAR(r.min_distance, -0.1, 1e-12);
}

TEST(LegQp, SettingsAndModelValidation) {
  auto field_of = [](const LegQpSettings& s) -> std::string {
    try {
      s.validate();
    } catch (const InvalidArgument& e) {
      return e.field();
    }
    return "";
  };
  LegQpSettings s;
  EXPECT_EQ(field_of(s), "");
  s.control_period = 0.0;
  EXPECT_EQ(field_of(s), "control_period");
  s = {};
  s.damping = 100.0;  // dt xi = 0.5 > d_i - d_s
  EXPECT_EQ(field_of(s), "damping");
  s = {};
  s.joint_damping = 50.0;  // dt xi_v = 0.25 > q_i - q_s
  EXPECT_EQ(field_of(s), "joint_damping");
  s = {};
  s.task_gain = 300.0;  // K dt > 1
  EXPECT_EQ(field_of(s), "task_gain");
  s = {};
  s.safety_distance = 0.3;
  EXPECT_EQ(field_of(s), "interaction_distance");
  s = {};
  s.stiffness_low = -1.0;
  EXPECT_EQ(field_of(s), "stiffness_low");
  s = {};
  s.waist_height_weight = 0.0;
  EXPECT_EQ(field_of(s), "waist_height_weight");
  s = {};
  s.fallback_task_weight = std::nan("");
  EXPECT_EQ(field_of(s), "fallback_task_weight");
  s = {};
  s.max_iterations = 0;
  EXPECT_EQ(field_of(s), "max_iterations");

  Synthetic syn;
  LegQpModel m = syn.model;
  m.collision_pairs.emplace_back(3, 3);
  EXPECT_THROW(LegQp(m, LegQpSettings{}), InvalidArgument);
  m = syn.model;
  m.collision_pairs.emplace_back(0, 10);
  EXPECT_THROW(LegQp(m, LegQpSettings{}), InvalidArgument);
  m = syn.model;
  m.upper_limits[4] = m.lower_limits[4] + 0.03;  // narrower than 2 q_s
  try {
    LegQp qp(m, LegQpSettings{});
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "upper_limits[4]");
  }
  m = syn.model;
  m.velocity_limits[0] = 0.0;
  EXPECT_THROW(LegQp(m, LegQpSettings{}), InvalidArgument);
}

// solve() allocates nothing, whatever path it takes (Ok, fallbacks, invalid input).
TEST(LegQp, SolveDoesNotAllocate) {
  std::mt19937 rng(18);
  for (const int variant : {0, 1, 2, 3, 4, 5}) {
    const bool soft = variant % 2 == 1;
    Synthetic syn;
    LegQpSettings s = settings_with(soft);
    s.eliminate_equalities = variant < 2 || variant >= 4;
    if (variant >= 4) s.waist_yaw_relaxation = variant == 4 ? WaistYawRelaxation::WhenInfeasible : WaistYawRelaxation::Always;
    LegQp qp(syn.model, s);
    int seen[4] = {0, 0, 0, 0};
    for (int t = 0; t < 400; ++t) {
      syn.randomize(rng, t % 2 == 0);
      if (t % 7 == 0) syn.in.swing_sole.pose.translation() += Eigen::Vector3d(5.0, 0.0, 0.0);  // relaxed stage 2/hold
      if (t % 5 == 0) syn.in.waist.pose.translation() += Eigen::Vector3d(5.0, 0.0, 0.0);       // relaxed stage 1/hold
      if (t % 11 == 0) syn.in.q[2] = 2.0;                                                     // hold
      if (t % 13 == 0) syn.in.waist.velocity[0] = std::nan("");                               // invalid
      Eigen::internal::set_is_malloc_allowed(false);
      ScopedAllocationCount counting;
      const LegQpResult& r = qp.solve(syn.in);
      const AllocationCount c = counting.stop();
      Eigen::internal::set_is_malloc_allowed(true);
      ASSERT_EQ(c.total(), 0) << "status " << to_string(r.status) << " at trial " << t;
      ++seen[static_cast<int>(r.status)];
    }
    for (int k = 0; k < 4; ++k) EXPECT_GT(seen[k], 0) << to_string(static_cast<QpStatus>(k));
  }
  // The counter works.
  ScopedAllocationCount counting;
  void* volatile p = std::malloc(16);  // volatile: the compiler may drop an unused malloc/free pair (it did at -O1 under ASan)
  const AllocationCount c = counting.stop();
  std::free(p);
  EXPECT_EQ(c.total(), 1);
}

// ---------------------------------------------------------------------------------------------
// hrp2like closed loop: q += qdot dt every cycle, kinematics recomputed by RobotModel::compute.

namespace {

/// Sphere-pair distances computed here, independently of the QP.
Eigen::VectorXd pair_distances(const RobotModel& robot, const LegKinematics& k) {
  const auto& pairs = robot.collision_pairs();
  Eigen::VectorXd d(pairs.size());
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const int a = pairs[p].first, b = pairs[p].second;
    d[p] = (k.sphere_centers.col(a) - k.sphere_centers.col(b)).norm() -
           robot.config().collision_spheres[a].radius - robot.config().collision_spheres[b].radius;
  }
  return d;
}

double min_jerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
}
double min_jerk_rate(double tau) {
  if (tau <= 0.0 || tau >= 1.0) return 0.0;
  return 30 * tau * tau * (1 - tau) * (1 - tau);
}

struct ClosedLoopStats {
  int cycles = 0;
  int status[4] = {0, 0, 0, 0};
  double min_distance = 1e9;
  double tolerance = 0.0;           ///< max over pairs and cycles of the derived tolerance -L
  double coarse_tolerance = 0.0;    ///< the a-priori bound rho dt (d_i - d_s) / (2 xi) max |qdot|_1^2
  double max_qdot_l1 = 0.0;
  double max_joint_excess = -1e9;   ///< max over joints of (q - (q+ - q_s)) and ((q- + q_s) - q)
  double max_velocity_ratio = 0.0;  ///< max |qdot_j| / qdot+_j
  double max_bound_excess = -1e9;   ///< max of L - h: must be <= 0
  double max_landing_error = 0.0;   ///< |swing sole - landing point| at the end of reachable steps
  int active_pair_cycles = 0;
};

/// Radius bound of the chain derivatives: for a point c moved by the chain from the support sole,
/// every entry of the second and third derivatives of c with respect to q (nested cross products of
/// unit joint axes with c - o_j) is at most the distance from c to a joint axis of its chain, which is
/// at most the path length along the links. hrp2like: a swing-leg sphere is at most 0.3 + 0.3 +
/// 2 (0.035 + 0.06) + 0.3 + 0.3 + |(0.09, 0.045)| = 1.49 m from the support ankle; a support-shank
/// sphere 0.25 m from the ankle; support-foot spheres do not move. Per pair rho_1 + rho_2 <= 1.75 m.
constexpr double kRhoPair = 1.75;

/// One swing step from half sitting, support left, the right foot sent towards `target` (x, y in
/// the support frame) along a straight min-jerk line lifted by `height` and turned by `yaw`, the
/// waist raised by `waist_raise` (beyond the leg length: the knee dampers engage), with double
/// support before and after, the landing point moved by Eq. (10)-(11) as the pipeline does. Checked every cycle:
/// joints q_s inside their limits, velocities within theirs, and for every pair the derived bound
/// (docs/solver.md, "Discretization"): with h = d - d_s, k = dt xi / (d_i - d_s), delta = dt qdot,
///   h_{t+1} >= (1 - k) h_t - eps_t,  eps_t = -n_t^T (J_{t+1} - J_t) delta / 2 + (rho / 12) |delta|_1^3
///                                          + dt * (solver's violation of the row)
/// (first order: the damper row; second order: the trapezoid rule on the Jacobians at both ends;
/// third order: the chain bound rho), so h_t >= L_t with L_{t+1} = min(0, (1 - k) L_t - eps_t),
/// i.e. d >= d_s - tol_t, tol_t = -L_t a discounted sum of the one-cycle errors, and a priori
/// tol <= rho dt (d_i - d_s) / (2 xi) max |qdot|_1^2. A pair beyond d_i (no row) restarts at L = 0,
/// which needs h_{t+1} >= 0: it moves at most dt |ddot| << d_i - d_s in one cycle (checked).
void run_step(const RobotModel& robot, LegQp& qp, const Eigen::Vector2d& target, double height, double yaw,
              double waist_raise, ClosedLoopStats& st, bool expect_reachable) {
  const LegQpSettings& s = qp.settings();
  const double dt = s.control_period;
  const double k_rate = dt * s.damping / (s.interaction_distance - s.safety_distance);
  const auto& pairs = robot.collision_pairs();
  const int np = static_cast<int>(pairs.size());
  LegKinematics kin;
  kin.resize(robot.n_spheres());
  Vector12 q = robot.config().half_sitting;
  robot.compute(q, Side::Left, kin);
  const Eigen::Isometry3d waist_ref = kin.waist_in_support;
  const Eigen::Isometry3d start = kin.swing_sole_in_support;
  Eigen::Isometry3d goal = start;
  goal.translation().head<2>() = target;
  goal.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double t_ds = 0.1, t_ss = 0.8, t_end = 0.3;
  const int n = static_cast<int>(std::lround((t_ds + t_ss + t_end) / dt));
  Eigen::VectorXd L = Eigen::VectorXd::Zero(np), prev_h, prev_viol = Eigen::VectorXd::Zero(np);
  Eigen::Matrix3Xd prev_normal(3, np);
  Eigen::MatrixXd prev_rows(np, kLegDofs);
  Eigen::Matrix<bool, Eigen::Dynamic, 1> prev_active;
  Vector12 prev_qdot = Vector12::Zero();
  for (int c = 0; c < n; ++c) {
    const double t = c * dt;
    const double tau = std::clamp((t - t_ds) / t_ss, 0.0, 1.0);
    const bool single = t >= t_ds && t < t_ds + t_ss;
    LegQpInput in;
    in.kinematics = &kin;
    in.q = q;
    in.waist.pose = waist_ref;
    in.waist.pose.translation().z() += waist_raise * min_jerk(tau);
    in.waist.velocity[2] = waist_raise * min_jerk_rate(tau) / t_ss;
    in.swing_relaxed = single;
    in.single_support_phase = tau;
    const double sp = min_jerk(tau), sv = min_jerk_rate(tau) / t_ss;
    in.swing_sole.pose = start;
    in.swing_sole.pose.translation() = (1 - sp) * start.translation() + sp * goal.translation();
    in.swing_sole.pose.translation().z() = height * 16 * tau * tau * (1 - tau) * (1 - tau);
    in.swing_sole.pose.linear() = Eigen::AngleAxisd(sp * yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    in.swing_sole.velocity.head<3>() = sv * (goal.translation() - start.translation());
    in.swing_sole.velocity[2] = single ? height * 32 * tau * (1 - tau) * (1 - 2 * tau) / t_ss : 0.0;
    in.swing_sole.velocity.tail<3>() = Eigen::Vector3d(0, 0, sv * yaw);

    // The state reached by the previous cycle against the derived bound.
    const Eigen::VectorXd dist = pair_distances(robot, kin);
    const Eigen::VectorXd h = dist.array() - s.safety_distance;
    st.min_distance = std::min(st.min_distance, dist.minCoeff());
    if (prev_h.size() > 0) {
      const Vector12 delta = dt * prev_qdot;
      const double third = kRhoPair / 12.0 * std::pow(delta.lpNorm<1>(), 3);
      st.coarse_tolerance =
          std::max(st.coarse_tolerance, 0.5 * kRhoPair * delta.lpNorm<1>() * delta.lpNorm<1>() / k_rate);
      for (int p = 0; p < np; ++p) {
        if (prev_active[p]) {
          ++st.active_pair_cycles;
          const int a = pairs[p].first, b = pairs[p].second;
          const Matrix3x12 dJ = kin.sphere_jacobians.middleRows<3>(3 * a) - kin.sphere_jacobians.middleRows<3>(3 * b);
          const double second = -0.5 * (prev_normal.col(p).transpose() * dJ * delta - prev_rows.row(p) * delta)(0);
          const double eps = second + third + dt * prev_viol[p];
          L[p] = std::min(0.0, (1 - k_rate) * L[p] - eps);
        } else {
          EXPECT_GE(h[p], 0.0);
          L[p] = 0.0;
        }
        st.max_bound_excess = std::max(st.max_bound_excess, L[p] - h[p]);
        st.tolerance = std::max(st.tolerance, -L[p]);
      }
    }
    for (int j = 0; j < kLegDofs; ++j) {
      st.max_joint_excess = std::max({st.max_joint_excess, q[j] - (robot.upper_limits()[j] - s.joint_safety),
                                      (robot.lower_limits()[j] + s.joint_safety) - q[j]});
    }

    const LegQpResult& r = qp.solve(in);
    ++st.cycles;
    ++st.status[static_cast<int>(r.status)];
    EXPECT_TRUE(r.qdot.allFinite());
    EXPECT_NEAR(r.min_distance, dist.minCoeff(), 1e-12);
    for (int j = 0; j < kLegDofs; ++j)
      st.max_velocity_ratio = std::max(st.max_velocity_ratio, std::abs(r.qdot[j]) / robot.velocity_limits()[j]);
    st.max_qdot_l1 = std::max(st.max_qdot_l1, r.qdot.lpNorm<1>());
    prev_h = h;
    prev_qdot = r.qdot;
    prev_active = qp.pair_active();
    prev_normal = qp.pair_normals();
    for (int p = 0; p < np; ++p) {
      prev_rows.row(p) = qp.C().block<1, kLegDofs>(qp.n_joint_rows() + p, 0);
      prev_viol[p] = std::max(0.0, qp.d()[qp.n_joint_rows() + p] - prev_rows.row(p).dot(r.qdot));
    }
    if (single) goal.translation().head<2>() -= dt * r.e.head<2>();  // landing modification, Eq. (10)-(11)

    q += dt * r.qdot;
    robot.compute(q, Side::Left, kin);
  }
  if (expect_reachable) {
    st.max_landing_error =
        std::max(st.max_landing_error, (kin.swing_sole_in_support.translation() - goal.translation()).norm());
  }
}

}  // namespace

TEST(LegQpHrp2like, DimensionsOfThePapersConfiguration) {
  const RobotModel robot(legmotion::testing::hrp2like_config());
  const LegQp qp(robot, LegQpSettings{});
  EXPECT_EQ(qp.n_variables(), 14);
  EXPECT_EQ(qp.n_equalities(), 12);
  EXPECT_EQ(qp.n_joint_rows(), 24);
  EXPECT_EQ(qp.n_collision_rows(), 25);
  EXPECT_EQ(qp.n_inequalities(), 49);
  LegQpSettings soft;
  soft.soft_waist_height = true;
  const LegQp qp3(robot, soft);
  EXPECT_EQ(qp3.n_variables(), 15);
  EXPECT_EQ(qp3.n_inequalities(), 49);
}

// Targets that cross the support leg (y > -0.1: the right foot sent onto or past the left one)
// and far ones that stretch the knee: the pairs never come closer than d_s minus the derived
// tolerance, the joints stay q_s inside their limits and the velocities within theirs.
namespace {

void print_stats(const char* name, bool soft, const ClosedLoopStats& st) {
  std::printf("%s, soft_waist %d: %d cycles, ok %d relaxed %d hold %d; min distance %.6f m, derived tolerance "
              "%.2e m (a priori %.2e), max |qdot|_1 %.2f rad/s, max |qdot|/limit %.3f, joint excess %.2e rad, "
              "bound excess %.2e m over %d active pair-cycles, landing error %.2e m\n",
              name, soft, st.cycles, st.status[0], st.status[1], st.status[2], st.min_distance, st.tolerance,
              st.coarse_tolerance, st.max_qdot_l1, st.max_velocity_ratio, st.max_joint_excess, st.max_bound_excess,
              st.active_pair_cycles, st.max_landing_error);
}

/// The properties that hold whatever the references: derived distance bound, joint and velocity limits.
void expect_safe(const LegQpSettings& s, const ClosedLoopStats& st) {
  EXPECT_EQ(st.status[3], 0);
  EXPECT_GT(st.active_pair_cycles, 1000);  // the dampers were exercised
  EXPECT_LE(st.max_bound_excess, 1e-12);
  EXPECT_GE(st.min_distance, s.safety_distance - st.tolerance);
  EXPECT_LT(st.min_distance, s.safety_distance + 0.01);  // the targets did push the legs together
  EXPECT_LE(st.max_joint_excess, 1e-9);
  EXPECT_LE(st.max_velocity_ratio, 1.0 + 1e-9);
}

}  // namespace

// Targets that cross the support leg (y > -0.1: the right foot sent onto or past the left one),
// turned and lifted: the pairs never come closer than d_s minus the derived tolerance, the joints
// stay q_s inside their limits and the velocities within theirs; the QP is solved as posed.
TEST(LegQpHrp2like, ClosedLoopCrossingTargetsKeepDistancesAndLimits) {
  const RobotModel robot(legmotion::testing::hrp2like_config());
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> ux(-0.25, 0.35), uy(-0.12, 0.15), uyaw(-0.5, 0.5), uh(0.0, 0.08);
  for (const bool soft : {false, true}) {
    LegQpSettings s;
    s.soft_waist_height = soft;
    LegQp qp(robot, s);
    ClosedLoopStats st;
    for (int trial = 0; trial < 24; ++trial) {
      const Eigen::Vector2d target(ux(rng), uy(rng));
      run_step(robot, qp, target, uh(rng), uyaw(rng), 0.0, st, false);
    }
    // Reachable, non-crossing steps land where the reference says (W_e = 1e5 at the end).
    for (const Eigen::Vector2d& target : {Eigen::Vector2d(0.15, -0.2), Eigen::Vector2d(-0.1, -0.22)})
      run_step(robot, qp, target, 0.05, 0.0, 0.0, st, true);
    print_stats("crossing", soft, st);
    expect_safe(s, st);
    EXPECT_EQ(st.status[0], st.cycles);
    EXPECT_LT(st.tolerance, 2e-3);  // the derived tolerance of these motions is about 1 mm
    EXPECT_LT(st.max_landing_error, 1e-3);
  }
}

// References out of reach on top of crossing targets: the waist raised 0.1 m (beyond the stretched
// leg), turns up to 0.9 rad (past the hip-yaw range). The knee and hip dampers engage, cycles fall
// back to weighted tasks, and the same safety properties hold.
TEST(LegQpHrp2like, ClosedLoopUnreachableReferencesKeepDistancesAndLimits) {
  const RobotModel robot(legmotion::testing::hrp2like_config());
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> ux(-0.25, 0.35), uy(-0.12, 0.15), uyaw(-0.9, 0.9), uh(0.0, 0.08);
  for (const bool soft : {false, true}) {
    LegQpSettings s;
    s.soft_waist_height = soft;
    LegQp qp(robot, s);
    ClosedLoopStats st;
    for (int trial = 0; trial < 24; ++trial) {
      const Eigen::Vector2d target(ux(rng), uy(rng));
      run_step(robot, qp, target, uh(rng), uyaw(rng), trial % 2 == 0 ? 0.1 : 0.0, st, false);
    }
    print_stats("unreachable", soft, st);
    expect_safe(s, st);
    EXPECT_GT(st.status[1], 0);              // fallback 1 was needed and kept the constraints
    EXPECT_GT(st.max_joint_excess, -1e-3);   // a joint reached its damper's safety margin
  }
}

// The elimination of the equalities and EiquadprogFast taking them itself solve the
// same strictly convex problem: same minimiser, multipliers and status.
TEST(LegQp, EliminationMatchesTheFullProblem) {
  std::mt19937 rng(23);
  for (const bool soft : {false, true}) {
    Synthetic syn;
    LegQpSettings reduced = settings_with(soft), full = reduced;
    full.eliminate_equalities = false;
    LegQp qp_reduced(syn.model, reduced), qp_full(syn.model, full);
    int compared = 0;
    for (int t = 0; t < 300; ++t) {
      syn.randomize(rng, t % 3 != 0);
      const LegQpResult a = qp_reduced.solve(syn.in);
      const LegQpResult& b = qp_full.solve(syn.in);
      ASSERT_EQ(a.status, b.status) << t;
      if (a.status != QpStatus::Ok) continue;
      ++compared;
      const double scale = 1.0 + qp_full.solution().lpNorm<Eigen::Infinity>();
      EXPECT_LT((qp_reduced.solution() - qp_full.solution()).lpNorm<Eigen::Infinity>(), 1e-9 * scale);
      const double mscale = 1.0 + qp_full.equality_multipliers().lpNorm<Eigen::Infinity>() +
                            qp_full.inequality_multipliers().lpNorm<Eigen::Infinity>();
      EXPECT_LT((qp_reduced.equality_multipliers() - qp_full.equality_multipliers()).lpNorm<Eigen::Infinity>(),
                1e-8 * mscale);
      EXPECT_LT((qp_reduced.inequality_multipliers() - qp_full.inequality_multipliers()).lpNorm<Eigen::Infinity>(),
                1e-8 * mscale);
      EXPECT_EQ(a.active_set_size, b.active_set_size);
      EXPECT_LT(kkt(qp_full).max(), 1e-8);
    }
    EXPECT_GT(compared, 150);
  }
}
