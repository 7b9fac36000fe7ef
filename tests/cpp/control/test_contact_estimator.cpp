// Contacts from the ankle F/T sensors (contact_estimator.hpp): the CoP of a known pressure point,
// the ZMP of two feet, hysteresis of touch-down and lift-off.
#include <gtest/gtest.h>

#include <cmath>

#include "legmotion/control/contact_estimator.hpp"

namespace legmotion {
namespace {

// The wrench at the sensor s of a force f applied at the point p of the sole plane.
Wrench at_sensor(const Eigen::Vector3d& s, const Eigen::Vector3d& p, const Eigen::Vector3d& f) {
  Wrench w;
  w.force = f;
  w.torque = (p - s).cross(f);
  return w;
}

TEST(ContactEstimator, CopOfAPointForceAndZmpOfTwoFeet) {
  ContactSettings cs;
  cs.sensor_in_sole = Eigen::Vector3d(0.01, -0.005, 0.105);
  ContactEstimator c(cs);
  Wrench ft[2];
  ft[0] = at_sensor(cs.sensor_in_sole, Eigen::Vector3d(0.03, 0.02, 0), Eigen::Vector3d(5, -3, 300));
  ft[1] = at_sensor(cs.sensor_in_sole, Eigen::Vector3d(-0.04, -0.01, 0), Eigen::Vector3d(-2, 4, 100));
  Eigen::Isometry3d T[2] = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  T[0].translation() = Eigen::Vector3d(0.1, 0.1, 0);
  T[1].translation() = Eigen::Vector3d(0.3, -0.1, 0);
  T[1].linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const ContactEstimate& e = c.update(0.0, ft, T);
  EXPECT_NEAR((e.cop_in_sole[0] - Eigen::Vector2d(0.03, 0.02)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((e.cop_in_sole[1] - Eigen::Vector2d(-0.04, -0.01)).norm(), 0.0, 1e-12);
  const Eigen::Vector3d p0 = T[0] * Eigen::Vector3d(0.03, 0.02, 0), p1 = T[1] * Eigen::Vector3d(-0.04, -0.01, 0);
  const Eigen::Vector2d zmp = (300 * p0.head<2>() + 100 * p1.head<2>()) / 400;
  EXPECT_NEAR((e.zmp - zmp).norm(), 0.0, 1e-12);
}

TEST(ContactEstimator, TouchdownAndLiftoffWithHysteresis) {
  ContactEstimator c;
  Eigen::Isometry3d T[2] = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  Wrench ft[2];
  ft[1].force.z() = 300;
  const double forces[] = {300, 30, 10, 30, 45, 60, 30, 15};
  const bool contact[] = {true, true, false, false, false, true, true, false};
  for (int k = 0; k < 8; ++k) {
    ft[0].force.z() = forces[k];
    const ContactEstimate& e = c.update(0.01 * k, ft, T);
    EXPECT_EQ(e.contact[0], contact[k]) << k;
    EXPECT_EQ(e.touchdown[0], k == 5) << k;
    EXPECT_EQ(e.liftoff[0], k == 2 || k == 7) << k;
  }
  EXPECT_NEAR(c.estimate().last_touchdown[0], 0.05, 1e-12);
}

}  // namespace
}  // namespace legmotion
