// The constraint solver of Section III: joint velocities of the 12 leg joints from the waist and
// swing-sole references, under self-collision and joint dampers, with the stiffness-varying
// relaxation of the swing foot, Eq. (7)-(9) (and of the waist height, Eq. (12)).
//
// Variables x = q~ = [qdot; e], qdot in R^12, e = [e_x, e_y] (Eq. 9), + e_z (Eq. 12), + e_psi
// (waist yaw, Sec. VII; WaistYawRelaxation), + e_yaw (swing-sole yaw), in this order.
//   min  1/2 x^T H x + g^T x,     H = W = diag(I_12, W_e),  g = 0                   Eq. (7)-(8)
//   s.t. A x = b:   [J_waist S_waist; J_foot S_foot] x = [x'_waist; x'_foot]        (12 rows)
//        C x >= d:  qdot_j >= qdot_min_j,  -qdot_j >= -qdot_max_j                   Eq. (4)-(6) (24 rows)
//                   n_k^T (J_1k - J_2k) qdot >= -xi (d_k - d_s) / (d_i - d_s)      Eq. (3) (1 row per pair)
// (1/2 x^T W x has the minimiser of Eq. (7)'s x^T W x.) S_foot picks the swing-sole x and y rows,
// S_waist the waist z row (Eq. 12) and the waist yaw row (e_psi, weight waist_yaw_weight, when
// relaxed); all in the support-sole frame. Required velocities are the
// feed-forward plus a proportional correction of the pose error, so tracking errors do not drift:
//   x' = v_ref + K [p_ref - p; log(R_ref R^T)]
// (log of the rotation as a rotation vector in the support frame, like the Jacobians' angular
// rows). Hence e = x' - J qdot on the relaxed rows: how much slower the foot moves than asked,
// the input of the landing modification, Eq. (10)-(11).
// Double support (swing_relaxed = false): the S_foot columns are zero, so e_x = e_y = 0 and
// both soles are fixed. Single support: W_e(e_x, e_y) = StiffnessSchedule(phase).
// Rows never change: a pair farther than d_i, or a disabled constraint, keeps its row with the
// bound -kInactiveBound.
//
// Solver: eiquadprog's EiquadprogFast (Goldfarb-Idnani dual active set, the family of the paper's
// uQuadProg), preallocated, on the problem rescaled to an identity Hessian (y = H^{1/2} x), which
// makes its termination test scale-free. By default the 12 equalities are first eliminated: with
// J = [J_waist; J_foot] square and well conditioned (LU), y = [J^{-1} b; 0] + Z v with the null
// space Z = [-J^{-1} S~; I], leaving n_e = 2 or 3 variables for EiquadprogFast (same minimiser);
// a nearly singular J (stretched knee) is handed to EiquadprogFast with the 12 equalities.
// Whatever the solver reports, the solution is checked (finite, equality residual, inequality
// violation). Fallback chain, within the same cycle:
//   1. RelaxedTasks: the 6 waist rows become the objective term (w/2) |A_w x - b_w|^2
//      (w = fallback_task_weight); the 6 rows of the other sole stay equalities (the held sole
//      in double support, the swing sole's height and orientation in single support; only its
//      x, y relax, through e_x, e_y, as in Eq. 9), under the same inequalities. Stage 1 keeps the
//      sole's required velocity b_f; stage 2 (if stage 1 is infeasible) asks b_f = 0, the sole
//      keeping its current pose, which is feasible whenever qdot = 0 is;
//   2. HoldStill: qdot = 0, e = 0.
// So in every path the standing sole stays put and the swing sole keeps its height above the
// ground: no fallback trades a contact for the waist.
// Inputs with NaN/Inf give InvalidInput and hold still. solve() never allocates.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <utility>
#include <vector>

#include "legmotion/model/leg_kinematics.hpp"
#include "legmotion/model/robot_model.hpp"
#include "legmotion/solver/stiffness_schedule.hpp"
#include "legmotion/solver/velocity_damper.hpp"

namespace legmotion {

/// When the rotations about the vertical relax (the paper's Sec. VII: with both feet fixed the
/// solution space can be empty; relax the waist's rotation about the vertical axis): the waist
/// yaw row gets e_psi (weight waist_yaw_weight) and, in single support, the swing sole's yaw row
/// gets e_yaw (weight W_e of the stiffness schedule, like e_x, e_y: the sole is in the air).
/// Measured on the 110-degree turns, the cycles without a solution are in single support, with
/// the support and the swing hip yaws at their dampers together: both rows must give
/// (docs/solver.md).
enum class WaistYawRelaxation {
  Off,             ///< both yaw rows hard (the paper's Eq. 7-9)
  DoubleSupport,   ///< the waist yaw relaxed in double support only (the paper's proposal as written)
  Always,          ///< both relaxed in every cycle
  WhenInfeasible,  ///< hard; both relaxed only when the hard problem has no solution (a second solve)
};
/// "off", "double_support", "always", "when_infeasible".
const char* to_string(WaistYawRelaxation mode);

struct LegQpSettings {
  double control_period = 0.005;   ///< dt [s]
  bool collision_avoidance = true;  ///< Eq. (2)-(3) rows (off: every pair row inactive)
  bool joint_limits = true;         ///< Eq. (4)-(6) rows (off: the 24 joint rows inactive)
  bool soft_waist_height = false;   ///< Eq. (12): relax the waist z row, weight waist_height_weight
  double safety_distance = 0.03;       ///< d_s [m] (paper)
  double interaction_distance = 0.2;   ///< d_i [m] (paper)
  double damping = 1.5;                ///< xi [m/s] (paper)
  double joint_damping = 2.0;          ///< xi_v [rad/s]: time constant (q_i - q_s) / xi_v = 0.09 s
  double joint_influence = 0.2;        ///< q_i [rad] (11.5 deg)
  double joint_safety = 0.02;          ///< q_s [rad] (1.1 deg)
  double task_gain = 100.0;            ///< K [1/s]: K dt = 0.5, half the pose error removed per cycle
  double stiffness_high = 1e5;         ///< W_e at both ends of single support (paper)
  double stiffness_low = 1e3;          ///< W_e in the middle (paper)
  double stiffness_hold_fraction = 0.1;   ///< StiffnessScheduleSettings::hold_fraction
  double stiffness_ramp_fraction = 0.25;  ///< StiffnessScheduleSettings::ramp_fraction
  double waist_height_weight = 1.0;    ///< W_e of e_z (paper, Eq. 12)
  /// Yaw relaxation: e_psi (an extra variable whenever not Off) and e_yaw (Always and
  /// WhenInfeasible): the QP's size is fixed per setting.
  WaistYawRelaxation waist_yaw_relaxation = WaistYawRelaxation::Off;
  double waist_yaw_weight = 1e5;
  double fallback_task_weight = 1e4;   ///< w of fallback 1: damped least squares with damping 1/w
  double feasibility_tolerance = 1e-6; ///< accepted residual, relative to 1 + the row's |rhs|
  /// Eliminate the 12 equalities through an LU of [J_waist; J_foot] before EiquadprogFast (same
  /// minimiser, about 2x faster on hrp2like); false: EiquadprogFast always takes them as equality
  /// constraints.
  bool eliminate_equalities = true;
  int max_iterations = 200;            ///< active-set iterations per solve
  /// Throws InvalidArgument naming the field; also checks the discretization conditions
  /// dt xi <= d_i - d_s, dt xi_v <= q_i - q_s and K dt <= 1 (docs/solver.md).
  void validate() const;
  StiffnessScheduleSettings stiffness_schedule() const;
  SphereDamperParameters sphere_damper() const;
  JointDamperParameters joint_damper() const;
};

/// What the QP needs from the robot; built from a RobotModel, or by hand for tests.
struct LegQpModel {
  Vector12 lower_limits = Vector12::Constant(-1.0);     ///< q- [rad]
  Vector12 upper_limits = Vector12::Constant(1.0);      ///< q+ [rad]
  Vector12 velocity_limits = Vector12::Constant(5.0);   ///< qdot+ = -qdot- [rad/s]
  std::vector<double> sphere_radii;                     ///< [m], sphere order of LegKinematics
  std::vector<std::pair<int, int>> collision_pairs;     ///< sphere indices
  static LegQpModel from_robot(const RobotModel& model);
  /// Throws InvalidArgument naming the field.
  void validate() const;
};

/// A reference in the support-sole frame: pose and feed-forward velocity [v; w].
struct TaskReference {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 1> velocity = Eigen::Matrix<double, 6, 1>::Zero();
};

struct LegQpInput {
  const LegKinematics* kinematics = nullptr;  ///< at q, support sole = frame of everything
  Vector12 q = Vector12::Zero();              ///< joint angles [rad] (for the joint dampers)
  TaskReference waist;
  TaskReference swing_sole;
  bool swing_relaxed = false;         ///< single support: e_x, e_y relax the swing sole x, y
  double single_support_phase = 0.0;  ///< in [0, 1] (clamped), drives W_e
};

enum class QpStatus {
  Ok,            ///< Eq. (7) solved and checked
  RelaxedTasks,  ///< fallback 1: task equalities as weighted objectives
  HoldStill,     ///< fallback 2: qdot = 0
  InvalidInput   ///< NaN/Inf or missing input: held still
};
/// "ok", "relaxed", "hold", "invalid".
const char* to_string(QpStatus status);

struct LegQpResult {
  Vector12 qdot = Vector12::Zero();                 ///< [rad/s], always finite
  Eigen::Vector3d e = Eigen::Vector3d::Zero();      ///< [e_x, e_y, e_z] = x' - J qdot on relaxed rows, else 0
  QpStatus status = QpStatus::HoldStill;
  int solver_status = -1;           ///< EiquadprogFast status of Eq. (7) (0 optimal, 1 infeasible,
                                    ///< 2 unbounded, 3 max iterations, 4 redundant equalities); -1 not run
  int fallback_solver_status = -1;  ///< same for fallback 1; -1 not run
  double equality_residual = 0.0;     ///< |A x - b|_inf of Eq. (7) at the returned x
  double inequality_violation = 0.0;  ///< max(0, d - C x)_inf at the returned x
  int active_set_size = 0;  ///< active constraints of the accepted solve, equalities included
  double min_distance = 0.0;  ///< min over pairs of d [m] at the input (+inf without pairs or on invalid input)
  int iterations = 0;         ///< active-set iterations, all solves of the cycle
  double stiffness = 0.0;     ///< W_e of e_x, e_y used this cycle
  /// RelaxedTasks: 1 the sole rows tracked b_f, 2 they were held at zero velocity; 0 otherwise.
  int fallback_stage = 0;
  /// e_psi = x'_yaw - J_yaw qdot on the waist-yaw row when it was relaxed [rad/s], else 0.
  double e_yaw = 0.0;
  bool yaw_relaxed = false;  ///< the waist-yaw row was relaxed in the returned solution
  /// e_yaw = x'_yaw - J_yaw qdot on the swing-sole yaw row when relaxed [rad/s], else 0.
  double e_swing_yaw = 0.0;
};

class LegQp {
 public:
  LegQp(const RobotModel& model, const LegQpSettings& settings = {});
  LegQp(const LegQpModel& model, const LegQpSettings& settings = {});
  ~LegQp();
  LegQp(LegQp&&) noexcept;
  LegQp& operator=(LegQp&&) noexcept;
  LegQp(const LegQp&) = delete;
  LegQp& operator=(const LegQp&) = delete;

  /// Assembles and solves one cycle; never allocates, never throws for any input.
  const LegQpResult& solve(const LegQpInput& in);
  const LegQpResult& result() const;

  int n_variables() const;       ///< 12 + n_relaxed()
  int n_relaxed() const;         ///< 2, + 1 with soft_waist_height, + 1 or 2 with waist_yaw_relaxation
  int n_equalities() const;      ///< 12
  int n_inequalities() const;    ///< n_joint_rows() + n_collision_rows()
  int n_joint_rows() const;      ///< 24
  int n_collision_rows() const;  ///< one per collision pair

  // The last assembled Eq. (7): min 1/2 x'Hx + g'x s.t. A x = b, C x >= d. Row order of C: 12 rows
  // qdot_j >= qdot_min_j, 12 rows -qdot_j >= -qdot_max_j, then the pairs in model order.
  const Eigen::MatrixXd& H() const;
  const Eigen::VectorXd& g() const;
  const Eigen::MatrixXd& A() const;
  const Eigen::VectorXd& b() const;
  const Eigen::MatrixXd& C() const;
  const Eigen::VectorXd& d() const;
  /// Fallback 1 of the last cycle that needed it: min 1/2 x'H_f x + g_f'x s.t. A_f x = b_f,
  /// C x >= d, with H_f = H + w A_w'A_w, g_f = -w A_w'b_w (A_w, b_w: rows 0..5 of A, b, the
  /// waist; A_f: rows 6..11, the other sole), b_f = b's rows 6..11 (stage 1) or 0 (stage 2).
  const Eigen::MatrixXd& fallback_H() const;
  const Eigen::VectorXd& fallback_g() const;
  const Eigen::VectorXd& fallback_sole_target() const;
  /// x = [qdot; e] returned by the last solve (zero when held still).
  const Eigen::VectorXd& solution() const;
  /// Multipliers of the accepted solve: H x + g - A'lambda - C'mu = 0, mu >= 0 (fallback 1:
  /// H_f x + g_f - A'lambda - C'mu = 0 with lambda's waist rows 0; both 0 when held still).
  const Eigen::VectorXd& equality_multipliers() const;
  const Eigen::VectorXd& inequality_multipliers() const;
  /// Joint dampers of the last cycle, Eq. (5)-(6) (+-kInactiveBound when joint_limits is off).
  const Vector12& joint_lower_bounds() const;
  const Vector12& joint_upper_bounds() const;
  /// Sphere-pair dampers of the last cycle, one entry per pair: d, n, active (d < d_i).
  const Eigen::VectorXd& pair_distances() const;
  const Eigen::Matrix3Xd& pair_normals() const;
  const Eigen::Matrix<bool, Eigen::Dynamic, 1>& pair_active() const;
  /// Required velocities x' of the last cycle (= b).
  Eigen::Matrix<double, 6, 1> waist_velocity_required() const;
  Eigen::Matrix<double, 6, 1> swing_sole_velocity_required() const;

  const LegQpSettings& settings() const;
  const LegQpModel& model() const;
  const StiffnessSchedule& stiffness_schedule() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace legmotion
