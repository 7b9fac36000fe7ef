#include "legmotion/solver/leg_qp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <eiquadprog/eiquadprog-fast.hpp>

namespace legmotion {

namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using eiquadprog::solvers::EiquadprogFast;
using eiquadprog::solvers::EIQUADPROG_FAST_OPTIMAL;

constexpr int kJointRows = 2 * kLegDofs;
constexpr int kEqualities = 12;  // waist and swing sole, 6 + 6
constexpr int kSoleRows = 6;     // rows 6..11: the other sole (held in double support, swinging in single)
constexpr int kMaxRelaxed = 5;   // e_x, e_y, e_z, e_psi, e_yaw of the swing sole
constexpr double kMinTaskPivotRatio = 1e-8;  // below: the elimination hands over to the full problem
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Fixed (maximum) sizes: the elimination runs on the stack.
using Matrix12 = Eigen::Matrix<double, kLegDofs, kLegDofs>;
using Matrix12xE = Eigen::Matrix<double, kLegDofs, Eigen::Dynamic, 0, kLegDofs, kMaxRelaxed>;
using VectorE = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRelaxed, 1>;

bool positive_finite(double v) { return std::isfinite(v) && v > 0.0; }

/// log(R) as a rotation vector, robust near the identity and near pi.
Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond quat(R);
  if (quat.w() < 0.0) quat.coeffs() = -quat.coeffs();
  const double s = quat.vec().norm();
  if (s < 1e-12) return 2.0 * quat.vec();  // angle = 2 asin(s) ~ 2 s
  return (2.0 * std::atan2(s, quat.w()) / s) * quat.vec();
}

/// x' = v_ref + K [p_ref - p; log(R_ref R^T)], all in the support-sole frame.
Vector6 required_velocity(const TaskReference& ref, const Eigen::Isometry3d& current, double gain) {
  Vector6 v = ref.velocity;
  v.head<3>() += gain * (ref.pose.translation() - current.translation());
  v.tail<3>() += gain * rotation_log(ref.pose.linear() * current.linear().transpose());
  return v;
}

/// NaN and Inf propagate into a sum (Inf - Inf = NaN): a finite sum means finite entries, and a
/// sum that overflows only flags values near 1e308, which are no valid input either.
template <typename Derived>
bool finite(const Eigen::DenseBase<Derived>& m) {
  return std::isfinite(m.sum());
}
bool finite(const Eigen::Isometry3d& T) { return finite(T.matrix()); }

}  // namespace

// ---------------------------------------------------------------------------------------------
const char* to_string(WaistYawRelaxation mode) {
  switch (mode) {
    case WaistYawRelaxation::Off: return "off";
    case WaistYawRelaxation::DoubleSupport: return "double_support";
    case WaistYawRelaxation::Always: return "always";
    case WaistYawRelaxation::WhenInfeasible: return "when_infeasible";
  }
  return "off";
}

const char* to_string(QpStatus status) {
  switch (status) {
    case QpStatus::Ok: return "ok";
    case QpStatus::RelaxedTasks: return "relaxed";
    case QpStatus::HoldStill: return "hold";
    case QpStatus::InvalidInput: return "invalid";
  }
  return "invalid";
}

void LegQpSettings::validate() const {
  if (!positive_finite(control_period)) throw InvalidArgument("control_period", "must be finite and > 0");
  sphere_damper().validate();
  joint_damper().validate();
  if (control_period * damping > interaction_distance - safety_distance)
    throw InvalidArgument("damping", "control_period * damping must not exceed interaction_distance - "
                                     "safety_distance (discrete damper would overshoot d_s)");
  if (control_period * joint_damping > joint_influence - joint_safety)
    throw InvalidArgument("joint_damping", "control_period * joint_damping must not exceed joint_influence - "
                                           "joint_safety (discrete damper would overshoot q_s)");
  if (!std::isfinite(task_gain) || task_gain < 0.0 || task_gain * control_period > 1.0)
    throw InvalidArgument("task_gain", "must be finite, >= 0 and at most 1 / control_period");
  stiffness_schedule().validate();
  if (!positive_finite(waist_height_weight)) throw InvalidArgument("waist_height_weight", "must be finite and > 0");
  if (!positive_finite(fallback_task_weight)) throw InvalidArgument("fallback_task_weight", "must be finite and > 0");
  if (waist_yaw_relaxation != WaistYawRelaxation::Off && waist_yaw_relaxation != WaistYawRelaxation::DoubleSupport &&
      waist_yaw_relaxation != WaistYawRelaxation::Always && waist_yaw_relaxation != WaistYawRelaxation::WhenInfeasible)
    throw InvalidArgument("waist_yaw_relaxation", "unknown mode");
  if (!positive_finite(waist_yaw_weight)) throw InvalidArgument("waist_yaw_weight", "must be finite and > 0");
  if (!positive_finite(feasibility_tolerance) || feasibility_tolerance >= 1.0)
    throw InvalidArgument("feasibility_tolerance", "must be in (0, 1)");
  if (max_iterations < 1) throw InvalidArgument("max_iterations", "must be >= 1");
}

StiffnessScheduleSettings LegQpSettings::stiffness_schedule() const {
  StiffnessScheduleSettings s;
  s.high = stiffness_high;
  s.low = stiffness_low;
  s.hold_fraction = stiffness_hold_fraction;
  s.ramp_fraction = stiffness_ramp_fraction;
  return s;
}

SphereDamperParameters LegQpSettings::sphere_damper() const {
  SphereDamperParameters p;
  p.safety_distance = safety_distance;
  p.interaction_distance = interaction_distance;
  p.damping = damping;
  return p;
}

JointDamperParameters LegQpSettings::joint_damper() const {
  JointDamperParameters p;
  p.damping = joint_damping;
  p.influence = joint_influence;
  p.safety = joint_safety;
  return p;
}

LegQpModel LegQpModel::from_robot(const RobotModel& robot) {
  LegQpModel m;
  m.lower_limits = robot.lower_limits();
  m.upper_limits = robot.upper_limits();
  m.velocity_limits = robot.velocity_limits();
  m.sphere_radii.clear();
  for (const auto& s : robot.config().collision_spheres) m.sphere_radii.push_back(s.radius);
  m.collision_pairs = robot.collision_pairs();
  return m;
}

void LegQpModel::validate() const {
  for (int j = 0; j < kLegDofs; ++j) {
    const std::string idx = "[" + std::to_string(j) + "]";
    if (!std::isfinite(lower_limits[j]) || !std::isfinite(upper_limits[j]) || lower_limits[j] >= upper_limits[j])
      throw InvalidArgument("upper_limits" + idx, "joint limits must be finite with lower < upper");
    if (!positive_finite(velocity_limits[j]))
      throw InvalidArgument("velocity_limits" + idx, "must be finite and > 0");
  }
  for (std::size_t i = 0; i < sphere_radii.size(); ++i)
    if (!std::isfinite(sphere_radii[i]) || sphere_radii[i] < 0.0)
      throw InvalidArgument("sphere_radii[" + std::to_string(i) + "]", "must be finite and >= 0");
  const int n = static_cast<int>(sphere_radii.size());
  for (std::size_t p = 0; p < collision_pairs.size(); ++p) {
    const auto& pr = collision_pairs[p];
    if (pr.first < 0 || pr.first >= n || pr.second < 0 || pr.second >= n || pr.first == pr.second)
      throw InvalidArgument("collision_pairs[" + std::to_string(p) + "]", "needs two distinct sphere indices");
  }
}

// ---------------------------------------------------------------------------------------------
struct LegQp::Impl {
  LegQpSettings settings;
  LegQpModel model;
  StiffnessSchedule schedule;
  SphereDamperParameters sphere_params;
  JointDamperParameters joint_params;

  int ne = 2, n = 14, neq = kEqualities, nin = 24, npairs = 0;
  // Columns of e_z (Eq. 12), e_psi (waist yaw) and e_yaw (swing-sole yaw), -1 without.
  int col_ez = -1, col_epsi = -1, col_eyaw = -1;
  bool yaw_relaxed = false;         // the yaw columns are active this cycle
  bool swing_relaxed_now = false;

  // Eq. (7) as assembled (inspection) and its identity-Hessian form for the solver.
  Eigen::MatrixXd H, A, C, Hy, CEy;
  Eigen::VectorXd g, b, d, hsqrt, gy, ce0, ci0, y;
  // Eq. (7) with the equalities eliminated: A_y = [J S~], y = [y_p; 0] + Z v, Z = [-J^{-1} S~; I].
  int nz = 2;
  Eigen::PartialPivLU<Matrix12> lu;
  Matrix12 J = Matrix12::Identity();
  Matrix12xE JSB;
  Vector12 col = Vector12::Zero();
  bool lambda_pending = false;
  Vector12 yp = Vector12::Zero(), yq = Vector12::Zero();
  VectorE v;
  Eigen::MatrixXd Hz, CIz, CEz_none;
  Eigen::VectorXd gz, ci0z, z, ce_z_none;
  // Fallback 1: the waist rows as a cost, the sole rows kept as equalities.
  Eigen::MatrixXd Hf, CIf, CEf;
  Eigen::VectorXd gf, gfy, ce0f, yf;
  Eigen::VectorXd fallback_b;  // b_f of the last fallback stage
  Eigen::LLT<Eigen::MatrixXd> llt;
  // Outputs and scratch.
  Eigen::VectorXd x, lambda, mu, r_eq, r_in;
  Vector12 joint_lower = Vector12::Zero(), joint_upper = Vector12::Zero();
  Eigen::VectorXd pair_distance;
  Eigen::Matrix3Xd pair_normal;
  Eigen::Matrix<bool, Eigen::Dynamic, 1> pair_active;
  Eigen::Matrix3Xd last_normal;
  double eq_scale = 1.0, in_scale = 1.0;
  LegQpResult result;

  EiquadprogFast qp, qp_reduced, qp_fallback;

  Impl(const LegQpModel& m, const LegQpSettings& s)
      : settings(s), model(m), schedule(s.stiffness_schedule()) {
    settings.validate();
    model.validate();
    for (int j = 0; j < kLegDofs; ++j)
      if (model.upper_limits[j] - model.lower_limits[j] <= 2.0 * settings.joint_safety)
        throw InvalidArgument("upper_limits[" + std::to_string(j) + "]",
                              "joint range must exceed 2 * joint_safety, else the dampers contradict");
    sphere_params = settings.sphere_damper();
    joint_params = settings.joint_damper();
    col_ez = settings.soft_waist_height ? kLegDofs + 2 : -1;
    col_epsi = settings.waist_yaw_relaxation != WaistYawRelaxation::Off ? kLegDofs + (col_ez >= 0 ? 3 : 2) : -1;
    ne = 2 + (col_ez >= 0 ? 1 : 0) + (col_epsi >= 0 ? 1 : 0);
    const WaistYawRelaxation mode = settings.waist_yaw_relaxation;
    if (mode == WaistYawRelaxation::Always || mode == WaistYawRelaxation::WhenInfeasible) col_eyaw = kLegDofs + ne++;
    n = kLegDofs + ne;
    npairs = static_cast<int>(model.collision_pairs.size());
    nin = kJointRows + npairs;

    H.setIdentity(n, n);
    Hy.setIdentity(n, n);
    g.setZero(n);
    gy.setZero(n);
    hsqrt.setOnes(n);
    A.setZero(neq, n);
    CEy.setZero(neq, n);
    b.setZero(neq);
    ce0.setZero(neq);
    C.setZero(nin, n);
    C.topLeftCorner(kLegDofs, kLegDofs).setIdentity();
    C.block(kLegDofs, 0, kLegDofs, kLegDofs) = -Eigen::MatrixXd::Identity(kLegDofs, kLegDofs);
    d.setConstant(nin, -kInactiveBound);
    ci0.setConstant(nin, kInactiveBound);
    y.setZero(n);
    Hf.setIdentity(n, n);
    CIf.setZero(nin, n);
    CEf.setZero(kSoleRows, n);
    ce0f.setZero(kSoleRows);
    fallback_b.setZero(kSoleRows);
    gf.setZero(n);
    gfy.setZero(n);
    yf.setZero(n);
    llt.compute(Hf);
    x.setZero(n);
    lambda.setZero(neq);
    mu.setZero(nin);
    r_eq.setZero(neq);
    r_in.setZero(nin);
    pair_distance.setZero(npairs);
    pair_normal.setZero(3, npairs);
    pair_active.setConstant(npairs, false);
    last_normal.setZero(3, npairs);
    last_normal.row(1).setOnes();

    nz = n - neq;
    lu.compute(J);
    JSB.setZero(kLegDofs, nz);
    v.setZero(nz);
    Hz.setIdentity(nz, nz);
    CIz.setZero(nin, nz);
    CEz_none.setZero(0, nz);
    gz.setZero(nz);
    ci0z.setConstant(nin, kInactiveBound);
    z.setZero(nz);
    ce_z_none.setZero(0);

    qp.reset(n, neq, nin);
    qp.setMaxIter(settings.max_iterations);
    qp_reduced.reset(nz, 0, nin);
    qp_reduced.setMaxIter(settings.max_iterations);
    qp_fallback.reset(n, kSoleRows, nin);
    qp_fallback.setMaxIter(settings.max_iterations);
    // One solve of each on a trivial problem, so nothing is left to set up lazily.
    qp.solve_quadprog(Hy, gy, CEy, ce0, C, ci0, y);
    qp_reduced.solve_quadprog(Hz, gz, CEz_none, ce_z_none, CIz, ci0z, z);
    CEf.rightCols(kSoleRows).setIdentity();
    qp_fallback.solve_quadprog(Hy, gy, CEf, ce0f, CIf, ci0, yf);
    CEf.setZero();
    y.setZero();
    yf.setZero();
  }

  bool input_ok(const LegQpInput& in) const {
    if (in.kinematics == nullptr) return false;
    const LegKinematics& k = *in.kinematics;
    const int ns = static_cast<int>(model.sphere_radii.size());
    if (k.sphere_centers.cols() != ns || k.sphere_jacobians.rows() != 3 * ns) return false;
    return finite(in.q) && std::isfinite(in.single_support_phase) && finite(k.waist_in_support) &&
           finite(k.swing_sole_in_support) && finite(k.waist_jacobian) && finite(k.swing_sole_jacobian) &&
           finite(k.sphere_centers) && finite(k.sphere_jacobians) && finite(in.waist.pose) &&
           finite(in.waist.velocity) && finite(in.swing_sole.pose) && finite(in.swing_sole.velocity);
  }

  void assemble(const LegQpInput& in) {
    const LegKinematics& k = *in.kinematics;
    // Equalities, Eq. (8): [J S] x = x'.
    A.block<6, kLegDofs>(0, 0) = k.waist_jacobian;
    A.block<6, kLegDofs>(6, 0) = k.swing_sole_jacobian;
    A.rightCols(ne).setZero();
    if (in.swing_relaxed) {
      A(6, kLegDofs) = 1.0;      // swing sole x  <- e_x
      A(7, kLegDofs + 1) = 1.0;  // swing sole y  <- e_y
    }
    if (col_ez >= 0) A(2, col_ez) = 1.0;  // waist z <- e_z, Eq. (12)
    // Waist yaw <- e_psi (Sec. VII): row 5 is the waist's angular velocity about S's vertical.
    const WaistYawRelaxation mode = settings.waist_yaw_relaxation;
    yaw_relaxed = mode == WaistYawRelaxation::Always || (mode == WaistYawRelaxation::DoubleSupport && !in.swing_relaxed);
    swing_relaxed_now = in.swing_relaxed;
    set_yaw_columns(in.swing_relaxed);
    b.head<6>() = required_velocity(in.waist, k.waist_in_support, settings.task_gain);
    b.tail<6>() = required_velocity(in.swing_sole, k.swing_sole_in_support, settings.task_gain);

    // Objective, W = diag(I, W_e). In double support e_x, e_y touch no constraint: any weight pins them to 0.
    result.stiffness = in.swing_relaxed ? schedule.weight(in.single_support_phase) : settings.stiffness_high;
    H(kLegDofs, kLegDofs) = result.stiffness;
    H(kLegDofs + 1, kLegDofs + 1) = result.stiffness;
    if (col_eyaw >= 0) H(col_eyaw, col_eyaw) = result.stiffness;
    if (col_ez >= 0) H(col_ez, col_ez) = settings.waist_height_weight;
    if (col_epsi >= 0) H(col_epsi, col_epsi) = settings.waist_yaw_weight;

    // Joint dampers, Eq. (4)-(6).
    if (settings.joint_limits) {
      joint_velocity_bounds(in.q, model.lower_limits, model.upper_limits, model.velocity_limits, joint_params,
                            joint_lower, joint_upper);
    } else {
      joint_lower.setConstant(-kInactiveBound);
      joint_upper.setConstant(kInactiveBound);
    }
    d.head<kLegDofs>() = joint_lower;
    d.segment<kLegDofs>(kLegDofs) = -joint_upper;

    // Sphere-pair dampers, Eq. (2)-(3).
    result.min_distance = kInfinity;
    for (int p = 0; p < npairs; ++p) {
      const int i1 = model.collision_pairs[p].first, i2 = model.collision_pairs[p].second;
      const SpherePairDamper dmp = sphere_pair_damper(
          k.sphere_centers.col(i1), model.sphere_radii[i1], k.sphere_jacobians.middleRows<3>(3 * i1),
          k.sphere_centers.col(i2), model.sphere_radii[i2], k.sphere_jacobians.middleRows<3>(3 * i2), sphere_params,
          last_normal.col(p));
      C.block<1, kLegDofs>(kJointRows + p, 0) = dmp.row;
      d[kJointRows + p] = settings.collision_avoidance ? dmp.bound : -kInactiveBound;
      pair_distance[p] = dmp.distance;
      pair_normal.col(p) = dmp.normal;
      pair_active[p] = dmp.active;
      last_normal.col(p) = dmp.normal;
      result.min_distance = std::min(result.min_distance, dmp.distance);
    }

    // Scales of the acceptance tests.
    eq_scale = 1.0 + b.lpNorm<Eigen::Infinity>();
    in_scale = 1.0;
    for (int i = 0; i < nin; ++i)
      if (d[i] > -0.5 * kInactiveBound) in_scale = std::max(in_scale, 1.0 + std::abs(d[i]));
  }

  double equality_residual(const Eigen::VectorXd& v) {
    r_eq.noalias() = A * v;
    r_eq -= b;
    return r_eq.lpNorm<Eigen::Infinity>();
  }

  double inequality_violation(const Eigen::VectorXd& v) {
    r_in = d;
    r_in.noalias() -= C * v;
    return std::max(0.0, r_in.maxCoeff());
  }

  /// Equality k of `solver` is row k + eq_offset of A.
  void read_multipliers(const EiquadprogFast& solver, int eq_offset = 0) {
    lambda_pending = false;
    lambda.setZero();
    mu.setZero();
    const auto& u = solver.getLagrangeMultipliers();
    const auto& active = solver.getActiveSet();
    const int q = static_cast<int>(solver.getActiveSetSize());
    for (int i = 0; i < q; ++i) {
      const int idx = active[i];
      if (idx < 0)
        lambda[-idx - 1 + eq_offset] = u[i];
      else
        mu[idx] = u[i];
    }
    result.active_set_size = q;
  }

  /// Accepts x if it is finite and satisfies Eq. (7)'s constraints to the tolerance; keeps the
  /// residuals for the result.
  bool acceptable(const Eigen::VectorXd& v) {
    if (!v.allFinite()) return false;
    const double tol = settings.feasibility_tolerance;
    result.equality_residual = equality_residual(v);
    result.inequality_violation = inequality_violation(v);
    return result.equality_residual <= tol * eq_scale && result.inequality_violation <= tol * in_scale;
  }

  /// Eq. (7) in y = H^{1/2} x: identity Hessian, A's e columns scaled by W_e^{-1/2}. C has zero e
  /// columns, so it is its own scaled form.
  bool solve_primary() {
    for (int j = 0; j < n; ++j) hsqrt[j] = std::sqrt(H(j, j));
    return settings.eliminate_equalities ? solve_primary_eliminated() : solve_primary_full();
  }

  /// EiquadprogFast takes the 12 equalities itself.
  bool solve_primary_full() {
    CEy.leftCols<kLegDofs>() = A.leftCols<kLegDofs>();
    for (int j = kLegDofs; j < n; ++j) CEy.col(j) = A.col(j) / hsqrt[j];
    ce0 = -b;
    ci0 = -d;
    const auto status = qp.solve_quadprog(Hy, gy, CEy, ce0, C, ci0, y);
    result.solver_status = static_cast<int>(status);
    result.iterations += qp.getIteratios();
    x = y.cwiseQuotient(hsqrt);
    if (status != EIQUADPROG_FAST_OPTIMAL || !acceptable(x)) return false;
    read_multipliers(qp);
    return true;
  }

  /// The equalities eliminated first. The qdot block J = [J_waist; J_foot] of A_y = [J S~] is
  /// square: when it is well conditioned (LU pivots within a ratio of 1e-8), A_y y = b is solved by
  ///   y = [y_p; 0] + Z v,  y_p = J^{-1} b,  Z = [-J^{-1} S~; I],   v in R^{n_e},
  /// and EiquadprogFast solves
  ///   min 1/2 v'(Z^T Z)v + (Z^T y_p)' v  s.t.  (C Z) v >= d - C [y_p; 0].
  /// Same minimiser and inequality multipliers as the full problem; the equality multipliers
  /// follow from the qdot rows of stationarity, lambda = J^{-T} (y_q - C_q^T mu). A nearly singular
  /// J (a stretched knee) hands over to the full problem, where S~ may still make A_y full rank.
  bool solve_primary_eliminated() {
    J = A.leftCols<kLegDofs>();
    lu.compute(J);
    // Pivot ratio of the LU as the conditioning test (the L1 estimate costs more than the solve).
    const auto U = lu.matrixLU().diagonal().cwiseAbs();
    if (!(U.minCoeff() >= kMinTaskPivotRatio * U.maxCoeff())) return solve_primary_full();
    // [J^{-1} S~, J^{-1} b], column by column (the vector solves beat the blocked matrix solve here).
    for (int j = 0; j < nz; ++j) {
      col = A.col(kLegDofs + j) / hsqrt[kLegDofs + j];
      JSB.col(j) = lu.solve(col);
    }
    yp = lu.solve(b.head<kLegDofs>().eval());
    const auto JS = JSB.leftCols(nz);
    // Z^T Z = I + JS^T JS is well scaled (J well conditioned, S~ has entries W_e^{-1/2} <= 1):
    // eiquadprog's termination test, relative to trace(H) trace(L^{-T}), stays tight.
    Hz.setIdentity();
    Hz.noalias() += JS.transpose() * JS;
    gz.noalias() = -JS.transpose() * yp;
    // C Z: the joint rows of C are +-I, the pair rows n^T (J_1 - J_2).
    CIz.topRows<kLegDofs>() = -JS;
    CIz.middleRows<kLegDofs>(kLegDofs) = JS;
    if (npairs > 0) CIz.bottomRows(npairs).noalias() = -C.bottomLeftCorner(npairs, kLegDofs).lazyProduct(JS);
    ci0z.head<kLegDofs>() = yp - d.head<kLegDofs>();
    ci0z.segment<kLegDofs>(kLegDofs) = -yp - d.segment<kLegDofs>(kLegDofs);
    if (npairs > 0) {
      ci0z.tail(npairs) = -d.tail(npairs);
      ci0z.tail(npairs).noalias() += C.bottomLeftCorner(npairs, kLegDofs).lazyProduct(yp);
    }
    const auto status = qp_reduced.solve_quadprog(Hz, gz, CEz_none, ce_z_none, CIz, ci0z, z);
    result.solver_status = static_cast<int>(status);
    result.iterations += qp_reduced.getIteratios();
    v = z;
    yq = yp;
    yq.noalias() -= JS * v;
    x.head<kLegDofs>() = yq;
    x.tail(nz) = v.cwiseQuotient(hsqrt.tail(nz));
    if (status != EIQUADPROG_FAST_OPTIMAL || !acceptable(x)) return false;
    read_multipliers(qp_reduced);
    result.active_set_size += neq;
    lambda_pending = true;  // J^{-T} (y_q - C_q^T mu), computed when asked for
    return true;
  }

  /// The yaw relaxations of this cycle: waist yaw <- e_psi (row 5, the waist's angular velocity
  /// about S's vertical) and, in single support, swing-sole yaw <- e_yaw (row 11).
  void set_yaw_columns(bool swing_relaxed) {
    if (col_epsi >= 0) A(5, col_epsi) = yaw_relaxed ? 1.0 : 0.0;
    if (col_eyaw >= 0) A(11, col_eyaw) = yaw_relaxed && swing_relaxed ? 1.0 : 0.0;
  }

  /// WaistYawRelaxation::WhenInfeasible: Eq. (7) once more with the yaw relaxations active.
  bool retry_with_yaw_relaxed() {
    if (settings.waist_yaw_relaxation != WaistYawRelaxation::WhenInfeasible || yaw_relaxed) return false;
    yaw_relaxed = true;
    set_yaw_columns(swing_relaxed_now);
    if (solve_primary()) return true;
    yaw_relaxed = false;  // the fallbacks solve the problem as first posed
    set_yaw_columns(swing_relaxed_now);
    return false;
  }

  void update_lambda() {
    if (!lambda_pending) return;
    yq = x.head<kLegDofs>();
    yq.noalias() -= C.leftCols<kLegDofs>().transpose() * mu;
    lambda = lu.transpose().solve(yq);
    lambda_pending = false;
  }

  /// Fallback 1 (RelaxedTasks): the waist rows become the cost (w/2)|A_w x - b_w|^2, the six
  /// rows of the other sole stay equalities (the held sole in double support; the swing sole's
  /// height and orientation in single support, its x, y with their relaxation e_x, e_y):
  ///   min 1/2 x'(H + w A_w'A_w)x - w b_w'A_w x  s.t.  A_f x = b_f,  C x >= d,
  /// solved in y = L'x (H_f = LL'). Stage 2, if that is infeasible: the same with b_f = 0 (the
  /// sole keeps its current pose relative to the support, dropping only the K correction of its
  /// pose error), feasible whenever qdot = 0 is. Neither stage ever trades the sole for the waist.
  bool solve_fallback() {
    const double w = settings.fallback_task_weight;
    const auto Aw = A.topRows<6>();
    const auto Af = A.bottomRows<kSoleRows>();
    Hf.noalias() = Aw.transpose() * Aw;
    Hf *= w;
    Hf.diagonal() += H.diagonal();
    gf.noalias() = Aw.transpose() * b.head<6>();
    gf *= -w;
    llt.compute(Hf);
    if (llt.info() != Eigen::Success) return false;
    CIf = C;
    llt.matrixU().solveInPlace<Eigen::OnTheRight>(CIf);  // C L^{-T}
    CEf = Af;
    llt.matrixU().solveInPlace<Eigen::OnTheRight>(CEf);  // A_f L^{-T}
    gfy = gf;
    llt.matrixL().solveInPlace(gfy);  // L^{-1} g_f
    ci0 = -d;
    const double tol = settings.feasibility_tolerance;
    for (int stage = 1; stage <= 2; ++stage) {
      if (stage == 1)
        fallback_b = b.tail<kSoleRows>();
      else
        fallback_b.setZero();
      ce0f = -fallback_b;
      const auto status = qp_fallback.solve_quadprog(Hy, gfy, CEf, ce0f, CIf, ci0, yf);
      result.fallback_solver_status = static_cast<int>(status);
      result.iterations += qp_fallback.getIteratios();
      x = yf;
      llt.matrixU().solveInPlace(x);  // x = L^{-T} y
      if (status != EIQUADPROG_FAST_OPTIMAL || !x.allFinite()) continue;
      r_eq.tail<kSoleRows>().noalias() = Af * x;
      r_eq.tail<kSoleRows>() += ce0f;
      if (r_eq.tail<kSoleRows>().lpNorm<Eigen::Infinity>() > tol * (1.0 + ce0f.lpNorm<Eigen::Infinity>())) continue;
      if (inequality_violation(x) > tol * in_scale) continue;
      read_multipliers(qp_fallback, kEqualities - kSoleRows);
      result.fallback_stage = stage;
      return true;
    }
    return false;
  }

  void hold_still() {
    x.setZero();
    lambda_pending = false;
    lambda.setZero();
    mu.setZero();
    result.active_set_size = 0;
  }

  /// qdot, e = x' - J qdot on the relaxed rows, and the residuals at the returned x.
  void finish(const LegQpInput& in) {
    result.qdot = x.head<kLegDofs>();
    result.e.setZero();
    result.e_yaw = 0.0;
    result.e_swing_yaw = 0.0;
    result.yaw_relaxed = yaw_relaxed && (result.status == QpStatus::Ok || result.status == QpStatus::RelaxedTasks);
    if (result.status == QpStatus::Ok || result.status == QpStatus::RelaxedTasks) {
      if (in.swing_relaxed) {
        result.e[0] = b[6] - A.block<1, kLegDofs>(6, 0).dot(result.qdot);
        result.e[1] = b[7] - A.block<1, kLegDofs>(7, 0).dot(result.qdot);
      }
      if (col_ez >= 0) result.e[2] = b[2] - A.block<1, kLegDofs>(2, 0).dot(result.qdot);
      if (col_eyaw >= 0 && yaw_relaxed && in.swing_relaxed) result.e_swing_yaw = b[11] - A.block<1, kLegDofs>(11, 0).dot(result.qdot);
      if (yaw_relaxed) result.e_yaw = b[5] - A.block<1, kLegDofs>(5, 0).dot(result.qdot);
    }
    if (result.status != QpStatus::Ok) {  // Ok: computed by acceptable() at this x
      result.equality_residual = equality_residual(x);
      result.inequality_violation = inequality_violation(x);
    }
  }
};

// ---------------------------------------------------------------------------------------------
LegQp::LegQp(const RobotModel& model, const LegQpSettings& settings)
    : LegQp(LegQpModel::from_robot(model), settings) {}
LegQp::LegQp(const LegQpModel& model, const LegQpSettings& settings)
    : impl_(std::make_unique<Impl>(model, settings)) {}
LegQp::~LegQp() = default;
LegQp::LegQp(LegQp&&) noexcept = default;
LegQp& LegQp::operator=(LegQp&&) noexcept = default;

const LegQpResult& LegQp::solve(const LegQpInput& in) {
  Impl& m = *impl_;
  LegQpResult& r = m.result;
  r.solver_status = -1;
  r.fallback_solver_status = -1;
  r.iterations = 0;
  r.active_set_size = 0;
  r.fallback_stage = 0;
  if (!m.input_ok(in)) {
    m.hold_still();
    r.status = QpStatus::InvalidInput;
    r.qdot.setZero();
    r.e.setZero();
    r.e_yaw = 0.0;
    r.e_swing_yaw = 0.0;
    r.yaw_relaxed = false;
    r.equality_residual = 0.0;
    r.inequality_violation = 0.0;
    r.min_distance = kInfinity;
    r.stiffness = m.settings.stiffness_high;
    return r;
  }
  m.assemble(in);
  if (m.solve_primary()) {
    r.status = QpStatus::Ok;
  } else if (m.retry_with_yaw_relaxed()) {
    r.status = QpStatus::Ok;
  } else if (m.solve_fallback()) {
    r.status = QpStatus::RelaxedTasks;
  } else {
    m.hold_still();
    r.status = QpStatus::HoldStill;
  }
  m.finish(in);
  return r;
}

const LegQpResult& LegQp::result() const { return impl_->result; }
int LegQp::n_variables() const { return impl_->n; }
int LegQp::n_relaxed() const { return impl_->ne; }
int LegQp::n_equalities() const { return impl_->neq; }
int LegQp::n_inequalities() const { return impl_->nin; }
int LegQp::n_joint_rows() const { return kJointRows; }
int LegQp::n_collision_rows() const { return impl_->npairs; }
const Eigen::MatrixXd& LegQp::H() const { return impl_->H; }
const Eigen::VectorXd& LegQp::g() const { return impl_->g; }
const Eigen::MatrixXd& LegQp::A() const { return impl_->A; }
const Eigen::VectorXd& LegQp::b() const { return impl_->b; }
const Eigen::MatrixXd& LegQp::C() const { return impl_->C; }
const Eigen::VectorXd& LegQp::d() const { return impl_->d; }
const Eigen::MatrixXd& LegQp::fallback_H() const { return impl_->Hf; }
const Eigen::VectorXd& LegQp::fallback_g() const { return impl_->gf; }
const Eigen::VectorXd& LegQp::fallback_sole_target() const { return impl_->fallback_b; }
const Eigen::VectorXd& LegQp::solution() const { return impl_->x; }
const Eigen::VectorXd& LegQp::equality_multipliers() const {
  impl_->update_lambda();
  return impl_->lambda;
}
const Eigen::VectorXd& LegQp::inequality_multipliers() const { return impl_->mu; }
const Vector12& LegQp::joint_lower_bounds() const { return impl_->joint_lower; }
const Vector12& LegQp::joint_upper_bounds() const { return impl_->joint_upper; }
const Eigen::VectorXd& LegQp::pair_distances() const { return impl_->pair_distance; }
const Eigen::Matrix3Xd& LegQp::pair_normals() const { return impl_->pair_normal; }
const Eigen::Matrix<bool, Eigen::Dynamic, 1>& LegQp::pair_active() const { return impl_->pair_active; }
Eigen::Matrix<double, 6, 1> LegQp::waist_velocity_required() const { return impl_->b.head<6>(); }
Eigen::Matrix<double, 6, 1> LegQp::swing_sole_velocity_required() const { return impl_->b.tail<6>(); }
const LegQpSettings& LegQp::settings() const { return impl_->settings; }
const LegQpModel& LegQp::model() const { return impl_->model; }
const StiffnessSchedule& LegQp::stiffness_schedule() const { return impl_->schedule; }

}  // namespace legmotion
