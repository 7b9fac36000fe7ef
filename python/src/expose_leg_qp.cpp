// The constraint solver of Section III (Eq. 2-9, 12) with inspection of the assembled QP:
// min 1/2 x'Hx + g'x s.t. A x = b, C x >= d. Also binds the velocity dampers and the stiffness
// schedule it is built from.
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/vector.h>

#include "legmotion/solver/leg_qp.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::keyword_fields;
using legmotion_python::readable_repr;

namespace {

Eigen::Matrix4d pose_matrix(const Eigen::Isometry3d& T) { return T.matrix(); }

Eigen::Isometry3d pose_from(const Eigen::Matrix4d& M) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = M.topLeftCorner<3, 3>();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

/// Inspection returns copies: the QP's buffers are overwritten by the next solve.
template <typename T>
typename T::PlainObject copy(const T& m) {
  return m;
}

TaskReference make_reference(const Eigen::Matrix4d& pose, const Eigen::Matrix<double, 6, 1>& velocity) {
  TaskReference r;
  r.pose = pose_from(pose);
  r.velocity = velocity;
  return r;
}

}  // namespace

void expose_leg_qp(nb::module_& m) {
  // ---- velocity dampers, Eq. (2)-(6)
  m.attr("INACTIVE_BOUND") = kInactiveBound;

  nb::class_<SphereDamperParameters>(m, "SphereDamperParameters", "d_s, d_i, xi of Eq. (2).")
      .def(keyword_fields())
      .def_rw("safety_distance", &SphereDamperParameters::safety_distance)
      .def_rw("interaction_distance", &SphereDamperParameters::interaction_distance)
      .def_rw("damping", &SphereDamperParameters::damping)
      .def("validate", &SphereDamperParameters::validate);

  nb::class_<SpherePairDamper>(m, "SpherePairDamper", "One row of Eq. (3): row . qdot >= bound.")
      .def(readable_repr())
      .def_ro("row", &SpherePairDamper::row)
      .def_ro("bound", &SpherePairDamper::bound)
      .def_ro("distance", &SpherePairDamper::distance)
      .def_ro("normal", &SpherePairDamper::normal)
      .def_ro("active", &SpherePairDamper::active)
      .def_ro("used_fallback_normal", &SpherePairDamper::used_fallback_normal);

  m.def(
      "sphere_pair_damper",
      [](const Eigen::Vector3d& c1, double r1, const Matrix3x12& J1, const Eigen::Vector3d& c2, double r2,
         const Matrix3x12& J2, const SphereDamperParameters& p, const Eigen::Vector3d& fallback) {
        return sphere_pair_damper(c1, r1, J1, c2, r2, J2, p, fallback);
      },
      nb::arg("center_1"), nb::arg("radius_1"), nb::arg("jacobian_1"), nb::arg("center_2"), nb::arg("radius_2"),
      nb::arg("jacobian_2"), nb::arg("parameters") = SphereDamperParameters(),
      nb::arg("fallback_normal") = Eigen::Vector3d::UnitY().eval(), "Eq. (2)-(3) for one pair of spheres.");

  nb::class_<JointDamperParameters>(m, "JointDamperParameters", "xi_v, q_i, q_s of Eq. (5)-(6).")
      .def(keyword_fields())
      .def_rw("damping", &JointDamperParameters::damping)
      .def_rw("influence", &JointDamperParameters::influence)
      .def_rw("safety", &JointDamperParameters::safety)
      .def("validate", &JointDamperParameters::validate);

  nb::class_<JointVelocityBounds>(m, "JointVelocityBounds")
      .def(readable_repr())
      .def_ro("lower", &JointVelocityBounds::lower)
      .def_ro("upper", &JointVelocityBounds::upper);

  m.def(
      "joint_velocity_bounds",
      [](double q, double lo, double hi, double vmax, const JointDamperParameters& p) {
        return joint_velocity_bounds(q, lo, hi, vmax, p);
      },
      nb::arg("q"), nb::arg("lower_limit"), nb::arg("upper_limit"), nb::arg("velocity_limit"),
      nb::arg("parameters") = JointDamperParameters(), "Eq. (4)-(6) for one joint (continuous form).");

  // ---- stiffness schedule, W_e of Eq. (7)-(9)
  nb::class_<StiffnessScheduleSettings>(m, "StiffnessScheduleSettings")
      .def(keyword_fields())
      .def_rw("high", &StiffnessScheduleSettings::high)
      .def_rw("low", &StiffnessScheduleSettings::low)
      .def_rw("hold_fraction", &StiffnessScheduleSettings::hold_fraction)
      .def_rw("ramp_fraction", &StiffnessScheduleSettings::ramp_fraction)
      .def("validate", &StiffnessScheduleSettings::validate);

  nb::class_<StiffnessSchedule>(m, "StiffnessSchedule", "W_e over the single-support phase.")
      .def(nb::init<const StiffnessScheduleSettings&>(), nb::arg("settings") = StiffnessScheduleSettings())
      .def("weight", &StiffnessSchedule::weight, nb::arg("phase"))
      .def("log_slope_bound", &StiffnessSchedule::log_slope_bound)
      .def_prop_ro("settings", &StiffnessSchedule::settings);

  // ---- the QP, Eq. (7)-(9), (12)
  nb::enum_<WaistYawRelaxation>(m, "WaistYawRelaxation")
      .value("Off", WaistYawRelaxation::Off)
      .value("DoubleSupport", WaistYawRelaxation::DoubleSupport)
      .value("Always", WaistYawRelaxation::Always)
      .value("WhenInfeasible", WaistYawRelaxation::WhenInfeasible);

  nb::class_<LegQpSettings>(m, "LegQpSettings")
      .def(keyword_fields())
      .def_rw("control_period", &LegQpSettings::control_period)
      .def_rw("collision_avoidance", &LegQpSettings::collision_avoidance)
      .def_rw("joint_limits", &LegQpSettings::joint_limits)
      .def_rw("soft_waist_height", &LegQpSettings::soft_waist_height)
      .def_rw("safety_distance", &LegQpSettings::safety_distance)
      .def_rw("interaction_distance", &LegQpSettings::interaction_distance)
      .def_rw("damping", &LegQpSettings::damping)
      .def_rw("joint_damping", &LegQpSettings::joint_damping)
      .def_rw("joint_influence", &LegQpSettings::joint_influence)
      .def_rw("joint_safety", &LegQpSettings::joint_safety)
      .def_rw("task_gain", &LegQpSettings::task_gain)
      .def_rw("stiffness_high", &LegQpSettings::stiffness_high)
      .def_rw("stiffness_low", &LegQpSettings::stiffness_low)
      .def_rw("stiffness_hold_fraction", &LegQpSettings::stiffness_hold_fraction)
      .def_rw("stiffness_ramp_fraction", &LegQpSettings::stiffness_ramp_fraction)
      .def_rw("waist_height_weight", &LegQpSettings::waist_height_weight)
      .def_rw("waist_yaw_relaxation", &LegQpSettings::waist_yaw_relaxation)
      .def_rw("waist_yaw_weight", &LegQpSettings::waist_yaw_weight)
      .def_rw("fallback_task_weight", &LegQpSettings::fallback_task_weight)
      .def_rw("feasibility_tolerance", &LegQpSettings::feasibility_tolerance)
      .def_rw("max_iterations", &LegQpSettings::max_iterations)
      .def("validate", &LegQpSettings::validate)
      .def("stiffness_schedule", &LegQpSettings::stiffness_schedule)
      .def("sphere_damper", &LegQpSettings::sphere_damper)
      .def("joint_damper", &LegQpSettings::joint_damper);

  nb::class_<LegQpModel>(m, "LegQpModel", "Joint limits and collision geometry the QP needs.")
      .def(keyword_fields())
      .def_rw("lower_limits", &LegQpModel::lower_limits)
      .def_rw("upper_limits", &LegQpModel::upper_limits)
      .def_rw("velocity_limits", &LegQpModel::velocity_limits)
      .def_rw("sphere_radii", &LegQpModel::sphere_radii)
      .def_rw("collision_pairs", &LegQpModel::collision_pairs)
      .def_static("from_robot", &LegQpModel::from_robot, nb::arg("model"))
      .def("validate", &LegQpModel::validate);

  nb::class_<TaskReference>(m, "TaskReference", "Pose (4x4) and feed-forward velocity [v; w] in the support-sole frame.")
      .def(readable_repr())
      .def(nb::init<>())
      .def("__init__",
           [](TaskReference* r, const Eigen::Matrix4d& pose, const Eigen::Matrix<double, 6, 1>& velocity) {
             new (r) TaskReference(make_reference(pose, velocity));
           },
           nb::arg("pose"), nb::arg("velocity") = Eigen::Matrix<double, 6, 1>::Zero().eval())
      .def_prop_rw(
          "pose", [](const TaskReference& r) { return pose_matrix(r.pose); },
          [](TaskReference& r, const Eigen::Matrix4d& M) { r.pose = pose_from(M); })
      .def_rw("velocity", &TaskReference::velocity);

  nb::enum_<QpStatus>(m, "QpStatus")
      .value("Ok", QpStatus::Ok)
      .value("RelaxedTasks", QpStatus::RelaxedTasks)
      .value("HoldStill", QpStatus::HoldStill)
      .value("InvalidInput", QpStatus::InvalidInput);
  m.def("to_string", [](QpStatus s) { return to_string(s); }, nb::arg("status"));

  nb::class_<LegQpResult>(m, "LegQpResult")
      .def(readable_repr())
      .def_ro("qdot", &LegQpResult::qdot)
      .def_ro("e", &LegQpResult::e)
      .def_ro("status", &LegQpResult::status)
      .def_prop_ro("status_name", [](const LegQpResult& r) { return to_string(r.status); })
      .def_ro("solver_status", &LegQpResult::solver_status)
      .def_ro("fallback_solver_status", &LegQpResult::fallback_solver_status)
      .def_ro("fallback_stage", &LegQpResult::fallback_stage)
      .def_ro("e_yaw", &LegQpResult::e_yaw)
      .def_ro("yaw_relaxed", &LegQpResult::yaw_relaxed)
      .def_ro("e_swing_yaw", &LegQpResult::e_swing_yaw)
      .def_ro("equality_residual", &LegQpResult::equality_residual)
      .def_ro("inequality_violation", &LegQpResult::inequality_violation)
      .def_ro("active_set_size", &LegQpResult::active_set_size)
      .def_ro("min_distance", &LegQpResult::min_distance)
      .def_ro("iterations", &LegQpResult::iterations)
      .def_ro("stiffness", &LegQpResult::stiffness);

  nb::class_<LegQp>(m, "LegQp", "Eq. (7)-(9), (12): min 1/2 x'Hx + g'x s.t. A x = b, C x >= d, x = [qdot; e].")
      .def(nb::init<const RobotModel&, const LegQpSettings&>(), nb::arg("model"),
           nb::arg("settings") = LegQpSettings())
      .def(nb::init<const LegQpModel&, const LegQpSettings&>(), nb::arg("model"),
           nb::arg("settings") = LegQpSettings())
      .def(
          "solve",
          [](LegQp& qp, const LegKinematics& kinematics, const Vector12& q, const TaskReference& waist,
             const TaskReference& swing_sole, bool swing_relaxed, double single_support_phase) {
            LegQpInput in;
            in.kinematics = &kinematics;
            in.q = q;
            in.waist = waist;
            in.swing_sole = swing_sole;
            in.swing_relaxed = swing_relaxed;
            in.single_support_phase = single_support_phase;
            return qp.solve(in);
          },
          nb::arg("kinematics"), nb::arg("q"), nb::arg("waist"), nb::arg("swing_sole"),
          nb::arg("swing_relaxed") = false, nb::arg("single_support_phase") = 0.0,
          "One cycle; returns a copy of the result.")
      .def_prop_ro("result", [](const LegQp& q) { return q.result(); })
      .def("n_variables", &LegQp::n_variables)
      .def("n_relaxed", &LegQp::n_relaxed)
      .def("n_equalities", &LegQp::n_equalities)
      .def("n_inequalities", &LegQp::n_inequalities)
      .def("n_joint_rows", &LegQp::n_joint_rows)
      .def("n_collision_rows", &LegQp::n_collision_rows)
      .def_prop_ro("H", [](const LegQp& q) { return copy(q.H()); })
      .def_prop_ro("g", [](const LegQp& q) { return copy(q.g()); })
      .def_prop_ro("A", [](const LegQp& q) { return copy(q.A()); })
      .def_prop_ro("b", [](const LegQp& q) { return copy(q.b()); })
      .def_prop_ro("C", [](const LegQp& q) { return copy(q.C()); })
      .def_prop_ro("d", [](const LegQp& q) { return copy(q.d()); })
      .def_prop_ro("fallback_H", [](const LegQp& q) { return copy(q.fallback_H()); })
      .def_prop_ro("fallback_g", [](const LegQp& q) { return copy(q.fallback_g()); })
      .def_prop_ro("fallback_sole_target", [](const LegQp& q) { return copy(q.fallback_sole_target()); })
      .def_prop_ro("solution", [](const LegQp& q) { return copy(q.solution()); })
      .def_prop_ro("equality_multipliers", [](const LegQp& q) { return copy(q.equality_multipliers()); })
      .def_prop_ro("inequality_multipliers", [](const LegQp& q) { return copy(q.inequality_multipliers()); })
      .def_prop_ro("joint_lower_bounds", [](const LegQp& q) { return copy(q.joint_lower_bounds()); })
      .def_prop_ro("joint_upper_bounds", [](const LegQp& q) { return copy(q.joint_upper_bounds()); })
      .def_prop_ro("pair_distances", [](const LegQp& q) { return copy(q.pair_distances()); })
      .def_prop_ro("pair_normals", [](const LegQp& q) { return copy(q.pair_normals()); })
      .def_prop_ro("pair_active", [](const LegQp& q) { return copy(q.pair_active()); })
      .def_prop_ro("waist_velocity_required", &LegQp::waist_velocity_required)
      .def_prop_ro("swing_sole_velocity_required", &LegQp::swing_sole_velocity_required)
      .def_prop_ro("settings", &LegQp::settings)
      .def_prop_ro("model", &LegQp::model)
      .def_prop_ro("stiffness_schedule", &LegQp::stiffness_schedule);
}
