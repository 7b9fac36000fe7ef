// The IMU complementary filter (base_estimator.hpp): converges to a constant tilt, learns the
// gyro bias, follows a rotation, and ignores a planned acceleration it is told about.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "legmotion/control/base_estimator.hpp"

namespace legmotion {
namespace {

const double g = 9.81;

Eigen::Vector3d specific_force(const Eigen::Quaterniond& R, const Eigen::Vector3d& a_world) {
  return R.conjugate() * (a_world + Eigen::Vector3d(0, 0, g));
}

double tilt_error(const Eigen::Quaterniond& est, const Eigen::Quaterniond& truth) {
  const Eigen::Vector3d ze = est.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d zt = truth.conjugate() * Eigen::Vector3d::UnitZ();
  return std::acos(std::min(1.0, ze.dot(zt)));
}

TEST(BaseEstimator, ConvergesToATiltAndLearnsTheBias) {
  BaseEstimator e;
  const Eigen::Quaterniond truth(Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 1, 0).normalized()));
  e.reset(Eigen::Quaterniond::Identity());
  const Eigen::Vector3d bias(0.002, -0.002, 0.002);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 20000; ++k) {  // 100 s
    Eigen::Vector3d w = bias, f = specific_force(truth, Eigen::Vector3d::Zero());
    for (int i = 0; i < 3; ++i) {
      w[i] += 0.005 * n(rng);
      f[i] += 0.02 * n(rng);
    }
    e.update(w, f, Eigen::Vector3d::Zero(), 0.005);
  }
  EXPECT_LE(tilt_error(e.orientation(), truth), 0.2 * M_PI / 180.0);
  EXPECT_LE((e.gyro_bias().head<2>() - bias.head<2>()).norm(), 5e-4);
}

TEST(BaseEstimator, FollowsARockingMotionWithAPlannedSway) {
  // The waist rocks (roll 0.3 deg at 3.5 Hz) while it sways laterally by +-5 cm at 0.6 Hz; the
  // sway's acceleration is known (planned), the rocking is not.
  BaseEstimator e;
  const double dt = 0.005;
  e.reset(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  double worst = 0.0;
  const double A = 0.3 * M_PI / 180.0, w_r = 2 * M_PI * 3.5, w_s = 2 * M_PI * 0.6;
  for (int k = 0; k <= 4000; ++k) {
    const double t = k * dt;
    const Eigen::Quaterniond R(Eigen::AngleAxisd(A * std::sin(w_r * t), Eigen::Vector3d::UnitX()));
    const Eigen::Vector3d w(A * w_r * std::cos(w_r * t), 0, 0);
    const Eigen::Vector3d a(0, -0.05 * w_s * w_s * std::sin(w_s * t), 0);
    // The rocking moves the IMU 0.6 m above its pivot: an acceleration the plan does not know.
    const Eigen::Vector3d a_rock(0, -0.6 * (-A * w_r * w_r * std::sin(w_r * t)), 0);
    e.update(w, specific_force(R, a + a_rock), a, dt);
    if (t > 2.0) worst = std::max(worst, tilt_error(e.orientation(), R));
  }
  EXPECT_LE(worst, 0.2 * M_PI / 180.0);
}

TEST(BaseEstimator, LevelFromTheAccelerometer) {
  BaseEstimator e;
  const Eigen::Quaterniond truth(Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitY()));
  e.reset_from_accelerometer(specific_force(truth, Eigen::Vector3d::Zero()), 0.4);
  EXPECT_LE(tilt_error(e.orientation(), truth), 1e-9);
  const Eigen::Matrix3d R = e.orientation().toRotationMatrix();
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), 0.4, 1e-3);
}

}  // namespace
}  // namespace legmotion
