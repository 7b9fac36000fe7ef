// Waist orientation from the IMU alone: a complementary filter on SO(3) with gyro bias
// estimation (Mahony, Hamel and Pflimlin 2008, "Nonlinear complementary filters on the special
// orthogonal group", the explicit complementary filter), as run on humanoids before the
// kinematics are trusted. Per cycle, with R the estimate (IMU to world), w the gyro, f the
// accelerometer (specific force) and a the acceleration the generator plans for the waist:
//   v_meas = f / |f|,   v_pred = R^T (a + g e_z) / |a + g e_z|,   e = v_meas x v_pred
//   R <- R exp((w - b + k_P e) dt),   b <- b - k_I e dt
// The planned acceleration a removes the walking motion from the accelerometer (without it the
// lateral sway of about 1 m/s^2 reads as a 5 deg tilt); what remains (rocking, impacts) is low
// passed with the time constant 1/k_P. Impacts are gated: a reading whose magnitude differs from
// |a + g e_z| by more than gate_acceleration only integrates the gyro. Yaw is unobservable
// and follows the gyro. Before walking, calibrate() on readings of the robot standing still sets
// the bias to their mean gyro rate and the tilt from their mean specific force (the residual
// bias, of order sigma_gyro / sqrt(n), is what k_I then tracks).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace legmotion {

struct BaseEstimatorSettings {
  double tilt_gain = 0.1;           ///< k_P [1/s] (time constant 10 s)
  double bias_gain = 0.05;          ///< k_I [1/s^2]
  double gravity = 9.81;            ///< [m/s^2]
  double gate_acceleration = 3.0;   ///< [m/s^2]
  void validate() const;
};

class BaseEstimator {
 public:
  explicit BaseEstimator(const BaseEstimatorSettings& settings = {});
  /// Starts from `orientation` (IMU to world) and a bias estimate.
  void reset(const Eigen::Quaterniond& orientation, const Eigen::Vector3d& bias = Eigen::Vector3d::Zero());
  /// Starts level with the accelerometer reading (standing still) and heading `yaw` [rad].
  void reset_from_accelerometer(const Eigen::Vector3d& accelerometer, double yaw);
  /// One reading of the robot standing still (before the walk): bias = mean gyro, orientation
  /// level with the mean specific force, heading `yaw` [rad].
  void calibrate(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accelerometer, double yaw);
  int calibration_samples() const { return n_cal_; }
  /// One step of dt [s]: gyro [rad/s], accelerometer [m/s^2] (IMU frame), planned acceleration
  /// of the IMU in the world [m/s^2].
  void update(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accelerometer,
              const Eigen::Vector3d& planned_acceleration, double dt);

  const Eigen::Quaterniond& orientation() const { return R_; }
  const Eigen::Vector3d& gyro_bias() const { return bias_; }
  /// Bias-corrected angular velocity, IMU frame [rad/s].
  const Eigen::Vector3d& angular_velocity() const { return omega_; }
  /// Angle between the IMU z axis and the vertical [rad].
  double tilt() const;
  /// Roll and pitch of the estimate (Z-Y-X Euler angles) [rad].
  Eigen::Vector2d roll_pitch() const;
  const BaseEstimatorSettings& settings() const { return settings_; }

 private:
  BaseEstimatorSettings settings_;
  Eigen::Quaterniond R_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_mean_ = Eigen::Vector3d::Zero(), acc_mean_ = Eigen::Vector3d::Zero();
  int n_cal_ = 0;
};

}  // namespace legmotion
