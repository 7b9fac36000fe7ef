// Contacts from the ankle F/T sensors (contact_estimator.hpp).
#include "legmotion/control/contact_estimator.hpp"

#include <cmath>

namespace legmotion {

void ContactSettings::validate() const {
  if (!sensor_in_sole.allFinite()) throw InvalidArgument("sensor_in_sole", "must be finite");
  if (!std::isfinite(liftoff_force) || liftoff_force <= 0.0)
    throw InvalidArgument("liftoff_force", "must be positive");
  if (!std::isfinite(touchdown_force) || touchdown_force < liftoff_force)
    throw InvalidArgument("touchdown_force", "must be at least liftoff_force");
}

ContactEstimator::ContactEstimator(const ContactSettings& settings) : settings_(settings) { settings_.validate(); }

const ContactEstimate& ContactEstimator::update(double t, const Wrench ft[2], const Eigen::Isometry3d sole_world[2]) {
  const Eigen::Vector3d& s = settings_.sensor_in_sole;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  double fz_total = 0.0;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d& f = ft[i].force;
    const Eigen::Vector3d& tau = ft[i].torque;
    const double fz = f.z();
    est_.normal_force[i] = fz;
    const bool was = est_.contact[i];
    const bool now = was ? fz > settings_.liftoff_force : fz > settings_.touchdown_force;
    est_.touchdown[i] = now && !was;
    est_.liftoff[i] = was && !now;
    if (est_.touchdown[i]) est_.last_touchdown[i] = t;
    if (est_.liftoff[i]) est_.last_liftoff[i] = t;
    est_.contact[i] = now;
    if (fz > settings_.liftoff_force) {
      est_.cop_in_sole[i] = Eigen::Vector2d(s.x() - (tau.y() + s.z() * f.x()) / fz,
                                            s.y() + (tau.x() - s.z() * f.y()) / fz);
    } else {
      est_.cop_in_sole[i].setZero();
    }
    // The ZMP takes every foot carrying any load, through its moment f_z p (no division by a
    // small f_z): a foot touching with 15 N 20 cm away moves the ZMP by 5 mm.
    if (fz > 0.0) {
      const Eigen::Vector3d fp(s.x() * fz - (tau.y() + s.z() * f.x()), s.y() * fz + (tau.x() - s.z() * f.y()), 0.0);
      const double fzw = (sole_world[i].linear() * f).z();
      moment += (sole_world[i].linear() * fp).head<2>() * (fzw / fz) + sole_world[i].translation().head<2>() * fzw;
      fz_total += fzw;
    }
  }
  est_.total_normal_force = fz_total;
  if (fz_total > settings_.liftoff_force) est_.zmp = moment / fz_total;
  return est_;
}

}  // namespace legmotion
