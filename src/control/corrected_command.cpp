// The corrected command (corrected_command.hpp, docs/simulation.md).
#include "legmotion/control/corrected_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "legmotion/model/robot_model.hpp"

namespace legmotion {

namespace {

bool finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

template <int N>
void check(const Eigen::Matrix<double, N, 1>& v, double limit, const char* field) {
  if (!v.allFinite()) throw InvalidArgument(field, "must be finite");
  if (v.cwiseAbs().maxCoeff() > limit)
    throw InvalidArgument(field, "must be at most " + std::to_string(limit) + " in magnitude");
}

// Moves `x` toward `target` by at most `step` (per component), returns the rate [1/s].
template <int N>
Eigen::Matrix<double, N, 1> approach(Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, N, 1>& target,
                                     double step, double dt) {
  const Eigen::Matrix<double, N, 1> d = (target - x).cwiseMax(-step).cwiseMin(step);
  x += d;
  return d / dt;
}

Eigen::Matrix3d tilt_rotation(const Eigen::Vector2d& rp) {
  return (Eigen::AngleAxisd(rp.x(), Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(rp.y(), Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

// Angular velocity (in the rotated frame's parent axes) of R_x(r) R_y(p) for rates (dr, dp).
Eigen::Vector3d tilt_rate(const Eigen::Vector2d& rp, const Eigen::Vector2d& rate) {
  return Eigen::Vector3d::UnitX() * rate.x() +
         Eigen::AngleAxisd(rp.x(), Eigen::Vector3d::UnitX()).toRotationMatrix() * Eigen::Vector3d::UnitY() * rate.y();
}

// A task in S seen from S_c = S R_t, which rotates at w_t (in S): p' = R_t^T p,
// v' = R_t^T (v - w_t x p), w' = R_t^T (w - w_t).
void to_tilted(TaskReference& r, const Eigen::Matrix3d& Rt, const Eigen::Vector3d& wt) {
  const Eigen::Vector3d p = r.pose.translation();
  const Eigen::Vector3d v = r.velocity.head<3>();
  const Eigen::Vector3d w = r.velocity.tail<3>();
  r.pose.linear() = Rt.transpose() * r.pose.linear();
  r.pose.translation() = Rt.transpose() * p;
  r.velocity.head<3>() = Rt.transpose() * (v - wt.cross(p));
  r.velocity.tail<3>() = Rt.transpose() * (w - wt);
}

double min_pair_distance(const RobotModel& model, const LegKinematics& kin) {
  const auto& spheres = model.config().collision_spheres;
  double dmin = std::numeric_limits<double>::infinity();
  for (const auto& pr : model.collision_pairs()) {
    const double d = (kin.sphere_centers.col(pr.first) - kin.sphere_centers.col(pr.second)).norm() -
                     spheres[pr.first].radius - spheres[pr.second].radius;
    dmin = std::min(dmin, d);
  }
  return dmin;
}

}  // namespace

void GeneratorCorrections::validate() const {
  check<3>(waist_offset, 0.1, "waist_offset");
  check<2>(support_tilt, 0.2, "support_tilt");
  check<3>(other_sole_offset, 0.1, "other_sole_offset");
  check<2>(other_sole_tilt, 0.2, "other_sole_tilt");
}

void CommandSettings::validate() const {
  if (!std::isfinite(max_offset_rate) || max_offset_rate <= 0.0)
    throw InvalidArgument("max_offset_rate", "must be positive and finite");
  if (!std::isfinite(max_tilt_rate) || max_tilt_rate <= 0.0)
    throw InvalidArgument("max_tilt_rate", "must be positive and finite");
}

CorrectedCommand::CorrectedCommand(const RobotModel& model, const LegQpSettings& qp, const CommandSettings& settings,
                                   const Vector12& q, Side support, const Eigen::Isometry3d& support_world)
    : model_(model), qp_(model, qp), settings_(settings), dt_(qp.control_period), kin_support_(support) {
  settings_.validate();
  kin_.resize(model.n_spheres());
  model_.compute(q, support, kin_);
  out_.q = q;
  out_.sole[index(support)] = support_world;
  out_.sole[index(other(support))] = support_world * kin_.swing_sole_in_support;
  out_.waist = support_world * kin_.waist_in_support;
  out_.min_distance = min_pair_distance(model_, kin_);
  (void)finite;
}

CorrectedCommand::~CorrectedCommand() = default;

const CommandOutput& CorrectedCommand::update(const LegQpInput& reference, Side support,
                                              const Eigen::Isometry3d& support_world, bool /*double_support*/) {
  const auto t0 = std::chrono::steady_clock::now();
  out_.active = true;
  if (support != kin_support_) {  // the generator moved its frame to the other sole
    model_.compute(out_.q, support, kin_);
    kin_support_ = support;
  }
  // Rate-limited corrections (no jump in the command) and their rates as feed-forward.
  // The other sole's corrections apply whether it is held (double support) or swings (single
  // support: a stabilizer's landing admittance); a controller returns them to zero in the air.
  const GeneratorCorrections& target = requested_;
  const double dp = settings_.max_offset_rate * dt_, dr = settings_.max_tilt_rate * dt_;
  const Eigen::Vector3d v_waist = approach<3>(applied_.waist_offset, target.waist_offset, dp, dt_);
  const Eigen::Vector2d r_tilt = approach<2>(applied_.support_tilt, target.support_tilt, dr, dt_);
  const Eigen::Vector3d v_other = approach<3>(applied_.other_sole_offset, target.other_sole_offset, dp, dt_);
  const Eigen::Vector2d r_other = approach<2>(applied_.other_sole_tilt, target.other_sole_tilt, dr, dt_);

  const Eigen::Matrix3d Rs = support_world.linear();
  const Eigen::Matrix3d Rt = tilt_rotation(applied_.support_tilt);
  const Eigen::Vector3d wt = tilt_rate(applied_.support_tilt, r_tilt);

  in_ = reference;
  in_.kinematics = &kin_;
  in_.q = out_.q;
  in_.waist.pose.translation() += Rs.transpose() * applied_.waist_offset;
  in_.waist.velocity.head<3>() += Rs.transpose() * v_waist;
  {
    const Eigen::Matrix3d Ro = tilt_rotation(applied_.other_sole_tilt);
    const Eigen::Matrix3d R_other = in_.swing_sole.pose.linear();
    in_.swing_sole.pose.translation() += applied_.other_sole_offset;
    in_.swing_sole.pose.linear() = R_other * Ro;
    in_.swing_sole.velocity.head<3>() += v_other;
    in_.swing_sole.velocity.tail<3>() += R_other * tilt_rate(applied_.other_sole_tilt, r_other);
  }
  to_tilted(in_.waist, Rt, wt);
  to_tilted(in_.swing_sole, Rt, wt);

  const LegQpResult& r = qp_.solve(in_);
  out_.q += r.qdot * dt_;
  out_.qdot = r.qdot;
  out_.qp_status = r.status;
  model_.compute(out_.q, support, kin_);
  Eigen::Isometry3d Sc = support_world;
  Sc.linear() = Rs * Rt;
  out_.sole[index(support)] = Sc;
  out_.sole[index(other(support))] = Sc * kin_.swing_sole_in_support;
  out_.waist = Sc * kin_.waist_in_support;
  out_.applied = applied_;
  out_.min_distance = min_pair_distance(model_, kin_);
  out_.time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  return out_;
}

}  // namespace legmotion
