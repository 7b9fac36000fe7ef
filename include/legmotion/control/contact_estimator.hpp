// Contacts from the ankle force/torque sensors: per foot the normal force, the centre of pressure
// in the sole frame, contact with hysteresis (touch-down and lift-off events), and the ZMP of both
// feet in the world.
//
// The sensor origin s = (s_x, s_y, s_z) is in the sole frame, the sole plane z = 0. The moment of
// the contact forces about the CoP p = (p_x, p_y, 0) has no x, y part:
//   p_x = s_x - (tau_y + s_z f_x) / f_z,    p_y = s_y + (tau_x - s_z f_y) / f_z
// (Kajita et al., "Introduction to Humanoid Robotics", Sec. 3.2). With the sole poses T_i in the
// world, the ZMP of both feet is the normal-force weighted mean of the world CoPs (every foot
// with a positive normal force; the CoP per foot only above liftoff_force).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "legmotion/common.hpp"
#include "legmotion/control/sensors.hpp"

namespace legmotion {

struct ContactSettings {
  Eigen::Vector3d sensor_in_sole = Eigen::Vector3d(0.0, 0.0, 0.105);  ///< F/T origin in the sole frame [m]
  double touchdown_force = 50.0;  ///< [N] normal force above which a foot is in contact
  double liftoff_force = 20.0;    ///< [N] below which it has lifted off (hysteresis)
  void validate() const;
};

struct ContactEstimate {
  bool contact[2] = {true, true};
  bool touchdown[2] = {false, false};  ///< the contact began this cycle
  bool liftoff[2] = {false, false};    ///< it ended this cycle
  double normal_force[2] = {0.0, 0.0};  ///< f_z in the sole frame [N]
  Eigen::Vector2d cop_in_sole[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};  ///< [m], 0 off contact
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();  ///< world [m] (previous value when no foot carries load)
  double total_normal_force = 0.0;  ///< [N]
  double last_touchdown[2] = {0.0, 0.0};  ///< time of the last event [s]
  double last_liftoff[2] = {-1.0, -1.0};
};

class ContactEstimator {
 public:
  explicit ContactEstimator(const ContactSettings& settings = {});
  /// One cycle at time t from the F/T readings and the sole poses in the world (allocation-free).
  const ContactEstimate& update(double t, const Wrench ft[2], const Eigen::Isometry3d sole_world[2]);
  const ContactEstimate& estimate() const { return est_; }
  const ContactSettings& settings() const { return settings_; }

 private:
  ContactSettings settings_;
  ContactEstimate est_;
};

}  // namespace legmotion
