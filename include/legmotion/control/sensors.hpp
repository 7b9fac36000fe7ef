// What a robot's sensors report in one control cycle: the only input of a controller
// (docs/simulation.md, "Sensors"). Ground truth never enters this struct.
#pragma once

#include <Eigen/Core>

#include "legmotion/model/leg_kinematics.hpp"

namespace legmotion {

/// A 6-axis force/torque reading: the force and moment the ground exerts on the foot through
/// the sensor, in the sensor frame (sole axes, origin at the sensor) [N, N m].
struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
};

struct Sensors {
  double t = 0.0;                                       ///< sample time [s]
  Vector12 q = Vector12::Zero();                        ///< joint encoders [rad], generator joint order
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();       ///< waist IMU angular velocity, IMU frame [rad/s]
  Eigen::Vector3d accelerometer = Eigen::Vector3d::Zero();  ///< specific force a - g, IMU frame [m/s^2]
  Wrench ft[2];                                         ///< ankle F/T sensors, [0] left, [1] right
};

}  // namespace legmotion
