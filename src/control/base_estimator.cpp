// Waist orientation from the IMU (base_estimator.hpp): explicit complementary filter on SO(3).
#include "legmotion/control/base_estimator.hpp"

#include <cmath>

#include "legmotion/common.hpp"

namespace legmotion {

void BaseEstimatorSettings::validate() const {
  auto nonneg = [](double v, const char* f) {
    if (!std::isfinite(v) || v < 0.0) throw InvalidArgument(f, "must be non-negative and finite");
  };
  nonneg(tilt_gain, "tilt_gain");
  nonneg(bias_gain, "bias_gain");
  nonneg(gate_acceleration, "gate_acceleration");
  if (!std::isfinite(gravity) || gravity <= 0.0) throw InvalidArgument("gravity", "must be positive");
}

BaseEstimator::BaseEstimator(const BaseEstimatorSettings& settings) : settings_(settings) { settings_.validate(); }

void BaseEstimator::reset(const Eigen::Quaterniond& orientation, const Eigen::Vector3d& bias) {
  R_ = orientation.normalized();
  bias_ = bias;
  omega_.setZero();
}

void BaseEstimator::reset_from_accelerometer(const Eigen::Vector3d& f, double yaw) {
  // The rotation taking the measured up direction (IMU frame) to the world's e_z, then the yaw.
  const Eigen::Vector3d up = f.norm() > 1e-9 ? Eigen::Vector3d(f.normalized()) : Eigen::Vector3d::UnitZ();
  const Eigen::Quaterniond level = Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix3d R = level.toRotationMatrix();
  const double yaw_now = std::atan2(R(1, 0), R(0, 0));
  reset(Eigen::AngleAxisd(yaw - yaw_now, Eigen::Vector3d::UnitZ()) * level, bias_);
}

void BaseEstimator::calibrate(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accelerometer, double yaw) {
  ++n_cal_;
  gyro_mean_ += (gyro - gyro_mean_) / n_cal_;
  acc_mean_ += (accelerometer - acc_mean_) / n_cal_;
  bias_ = gyro_mean_;
  reset_from_accelerometer(acc_mean_, yaw);
}

void BaseEstimator::update(const Eigen::Vector3d& gyro, const Eigen::Vector3d& f, const Eigen::Vector3d& a,
                           double dt) {
  const BaseEstimatorSettings& s = settings_;
  const Eigen::Vector3d expected = a + Eigen::Vector3d(0.0, 0.0, s.gravity);
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  const double fn = f.norm(), en = expected.norm();
  if (fn > 1e-9 && en > 1e-9 && std::abs(fn - en) <= s.gate_acceleration) {
    const Eigen::Vector3d v_meas = f / fn;
    const Eigen::Vector3d v_pred = R_.conjugate() * (expected / en);
    e = v_meas.cross(v_pred);
  }
  bias_ -= s.bias_gain * e * dt;
  omega_ = gyro - bias_;
  const Eigen::Vector3d w = (omega_ + s.tilt_gain * e) * dt;
  const double angle = w.norm();
  if (angle > 0.0) R_ = (R_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle))).normalized();
}

double BaseEstimator::tilt() const {
  const double zz = R_.toRotationMatrix()(2, 2);
  return std::acos(std::max(-1.0, std::min(1.0, zz)));
}

Eigen::Vector2d BaseEstimator::roll_pitch() const {
  const Eigen::Matrix3d R = R_.toRotationMatrix();
  return Eigen::Vector2d(std::atan2(R(2, 1), R(2, 2)), std::asin(std::max(-1.0, std::min(1.0, -R(2, 0)))));
}

}  // namespace legmotion
