#include "legmotion/cog/preview_control.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "legmotion/common.hpp"

using namespace legmotion;

namespace {

std::vector<CogSettings> settings_family() {
  std::vector<CogSettings> out(5);
  out[1].weight_input = 1e-8;
  out[2].control_period = 0.01;
  out[3].com_height = 0.6;
  out[3].preview_horizon = 1.0;
  out[4].weight_zmp = 10.0;
  out[4].weight_input = 1e-5;
  return out;
}

/// Right-hand side of the discrete algebraic Riccati equation at P.
Eigen::Matrix4d riccati_map(const PreviewControl& pc, const Eigen::Matrix4d& P) {
  const Eigen::Matrix4d& A = pc.augmented_A();
  const Eigen::Vector4d& B = pc.augmented_B();
  const double s = pc.settings().weight_input + B.dot(P * B);
  return A.transpose() * P * A - (A.transpose() * P * B) * (B.transpose() * P * A) / s +
         pc.augmented_Q();
}

}  // namespace

TEST(PreviewControl, GainsSolveTheDiscreteRiccatiEquation) {
  for (const CogSettings& s : settings_family()) {
    const PreviewControl pc(s);
    const Eigen::Matrix4d& P = pc.riccati_solution();
    const double residual = (riccati_map(pc, P) - P).norm() / P.norm();
    EXPECT_LT(residual, 1e-10) << "dt " << s.control_period << " R " << s.weight_input;
    EXPECT_LT((P - P.transpose()).norm(), 1e-12 * P.norm());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(P);
    EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-9 * P.norm());
    // The stabilising solution: the closed loop is strictly inside the unit circle.
    const double radius = pc.closed_loop().eigenvalues().cwiseAbs().maxCoeff();
    EXPECT_LT(radius, 1.0);
    EXPECT_EQ(pc.preview_length(), static_cast<int>(std::lround(s.preview_horizon / s.control_period)));
    EXPECT_DOUBLE_EQ(pc.preview_gains()(0), -pc.integral_gain());
  }
}

TEST(PreviewControl, CartTableMatricesIntegrateConstantJerk) {
  const PreviewControl pc{CogSettings{}};
  const double dt = 0.005, a = 0.81 / 9.81;
  // Exact integration of c''' = u over one period from (c, c', c'') = (1, 2, 3), u = 4.
  const Eigen::Vector3d x(1.0, 2.0, 3.0);
  const Eigen::Vector3d next = pc.A() * x + pc.B() * 4.0;
  EXPECT_NEAR(next(0), 1.0 + 2.0 * dt + 1.5 * dt * dt + 4.0 * dt * dt * dt / 6.0, 1e-15);
  EXPECT_NEAR(next(1), 2.0 + 3.0 * dt + 2.0 * dt * dt, 1e-15);
  EXPECT_NEAR(next(2), 3.0 + 4.0 * dt, 1e-15);
  EXPECT_NEAR(pc.C() * x, 1.0 - a * 3.0, 1e-15);
}

// The law must give the first increment of the optimal input sequence of the tracking problem,
// computed here by brute force: least squares over M >> N samples of
//   sum_{i=1..M} Q_e e_{k+i}^2 + R sum_{i=0..M-1} du_{k+i}^2
// from the same augmented state, with the reference increments of the window (zero beyond it).
// The finite-horizon optimum converges to the infinite-horizon one geometrically in M
// (closed-loop radius ~0.983 per sample, so M = 1200 leaves ~1e-9). The stacked least-squares
// form is solved by QR: the normal equations would square a condition number of ~1e6.
TEST(PreviewControl, InputIncrementIsTheBruteForceOptimum) {
  CogSettings s;
  PreviewControl pc(s);
  const int N = pc.preview_length();
  pc.reset(Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d(0.3, -0.2));
  // Drive it on a wandering reference to reach a state far from rest.
  auto reference = [](int k) {
    const double t = 0.005 * k;
    return Eigen::Vector2d(0.3 + 0.1 * std::sin(3.0 * t) + (t > 1.2 ? 0.15 : 0.0),
                           -0.2 + 0.08 * std::cos(5.0 * t));
  };
  for (int j = 0; j <= N; ++j) pc.set_reference(j, reference(j));
  PreviewControl::AxesState previous = pc.state();
  const int k0 = 150;
  for (int k = 0; k < k0; ++k) {
    previous = pc.state();
    pc.update(reference(k + 1 + N));
  }
  const PreviewControl::AxesState x = pc.state();
  const Eigen::Vector2d u_previous = pc.input();
  pc.update(reference(k0 + 1 + N));
  const Eigen::Vector2d du = pc.input() - u_previous;

  const int M = 1200;
  const Eigen::Matrix4d& At = pc.augmented_A();
  const Eigen::Vector4d& Bt = pc.augmented_B();
  // h(m) = [1 0 0 0] A~^m B~: effect of du_{k+l} on e_{k+l+1+m}.
  Eigen::VectorXd h(M);
  Eigen::Vector4d v = Bt;
  for (int m = 0; m < M; ++m) {
    h(m) = v(0);
    v = At * v;
  }
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Zero(M, M);
  for (int i = 0; i < M; ++i)
    for (int l = 0; l <= i; ++l) Phi(i, l) = h(i - l);
  Eigen::MatrixXd stacked(2 * M, M);
  stacked << std::sqrt(s.weight_zmp) * Phi,
      std::sqrt(s.weight_input) * Eigen::MatrixXd::Identity(M, M);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(stacked);
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::Vector4d z;
    z(0) = pc.C() * x.col(axis) - reference(k0)(axis);
    z.tail<3>() = x.col(axis) - previous.col(axis);
    Eigen::VectorXd e_free(M);
    for (int i = 1; i <= M; ++i) {
      const double dp = i <= N ? reference(k0 + i)(axis) - reference(k0 + i - 1)(axis) : 0.0;
      z = At * z - Eigen::Vector4d::Unit(0) * dp;
      e_free(i - 1) = z(0);
    }
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * M);
    rhs.head(M) = -std::sqrt(s.weight_zmp) * e_free;
    const Eigen::VectorXd du_star = qr.solve(rhs);
    EXPECT_NEAR(du(axis), du_star(0), 1e-6 * (1.0 + std::abs(du_star(0)))) << "axis " << axis;
  }
}

// From rest at the origin, on a reference that never changes and stays at the origin over the
// first horizon, the incremental law summed over time is Kajita's
// u_k = -G_i sum e - G_x x_k - sum_j G_p(j) p_{k+j}.
TEST(PreviewControl, SumsToKajitasLawOnAnUnchangedReference) {
  PreviewControl pc{CogSettings{}};
  const int N = pc.preview_length();
  auto reference = [](int k) {
    const double t = 0.005 * k;
    const double step = t < 1.7 ? 0.0 : t < 1.8 ? (t - 1.7) / 0.1 : 1.0;
    return Eigen::Vector2d(0.2 * step, -0.1 * std::sin(2.0 * t) * step);
  };
  pc.reset(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  for (int j = 0; j <= N; ++j) pc.set_reference(j, reference(j));
  Eigen::Matrix<double, 3, 2> x = Eigen::Matrix<double, 3, 2>::Zero();
  Eigen::Vector2d error_sum = Eigen::Vector2d::Zero();
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    error_sum += (pc.C() * x).transpose() - reference(k);
    Eigen::Vector2d preview = Eigen::Vector2d::Zero();
    for (int j = 1; j <= N; ++j) preview += pc.preview_gains()(j - 1) * reference(k + j);
    const Eigen::Vector2d u =
        -pc.integral_gain() * error_sum - (pc.state_gain() * x).transpose() - preview;
    x = pc.A() * x + pc.B() * u.transpose();
    pc.update(reference(k + 1 + N));
    worst = std::max(worst, (pc.input() - u).cwiseAbs().maxCoeff() / (1.0 + u.norm()));
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(PreviewControl, StandingStillAnywhereIsAnEquilibrium) {
  PreviewControl pc{CogSettings{}};
  const Eigen::Vector2d far(1000.0, -500.0);
  pc.reset(far, far);
  for (int k = 0; k < 2000; ++k) pc.update(far);
  EXPECT_LT((pc.state().row(0).transpose() - far).norm(), 1e-9);
  EXPECT_LT(pc.state().bottomRows<2>().norm(), 1e-9);
  EXPECT_LT(pc.input().norm(), 1e-9);
}

TEST(PreviewControl, StateFollowsTheCartTableEveryCycle) {
  PreviewControl pc{CogSettings{}};
  pc.reset(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  for (int k = 0; k < 600; ++k) {
    const PreviewControl::AxesState before = pc.state();
    pc.update(Eigen::Vector2d(k > 100 ? 0.1 : 0.0, k > 200 ? -0.05 : 0.0));
    const PreviewControl::AxesState expected = pc.A() * before + pc.B() * pc.input().transpose();
    ASSERT_LT((pc.state() - expected).norm(), 1e-12);
  }
}

// A step of the reference seen through the whole horizon: the ZMP settles on it and the COG
// comes to rest over it (integral action: no steady-state error).
TEST(PreviewControl, SettlesOnAStepWithoutSteadyStateError) {
  PreviewControl pc{CogSettings{}};
  pc.reset(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  const Eigen::Vector2d target(0.1, -0.07);
  for (int k = 0; k < 2000; ++k) pc.update(k > 100 ? target : Eigen::Vector2d::Zero());
  EXPECT_LT((pc.zmp() - target).norm(), 1e-7);
  EXPECT_LT((pc.state().row(0).transpose() - target).norm(), 1e-7);
  EXPECT_LT(pc.state().row(1).norm(), 1e-7);
}

TEST(CogSettings, ValidateNamesTheBadField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const char* field;
    double CogSettings::*member;
    double bad;
  };
  const Case cases[] = {
      {"control_period", &CogSettings::control_period, 0.0},
      {"control_period", &CogSettings::control_period, -0.005},
      {"control_period", &CogSettings::control_period, nan},
      {"com_height", &CogSettings::com_height, 0.0},
      {"com_height", &CogSettings::com_height, -0.8},
      {"gravity", &CogSettings::gravity, 0.0},
      {"gravity", &CogSettings::gravity, std::numeric_limits<double>::infinity()},
      {"preview_horizon", &CogSettings::preview_horizon, -1.0},
      {"preview_horizon", &CogSettings::preview_horizon, 0.002},  // under one period
      {"weight_zmp", &CogSettings::weight_zmp, 0.0},
      {"weight_input", &CogSettings::weight_input, -1e-6},
      {"weight_input", &CogSettings::weight_input, nan},
  };
  EXPECT_NO_THROW(CogSettings{}.validate());
  for (const Case& c : cases) {
    CogSettings s;
    s.*(c.member) = c.bad;
    try {
      s.validate();
      ADD_FAILURE() << c.field << " = " << c.bad << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.field(), c.field);
    }
    EXPECT_THROW(PreviewControl{s}, InvalidArgument);
  }
}
