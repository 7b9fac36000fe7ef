// Bindings of verdict/check_limits.hpp, verdict/walk_checks.hpp and model/whole_body.hpp.
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cmath>
#include <cstdio>

#include "legmotion/model/whole_body.hpp"
#include "legmotion/verdict/check_limits.hpp"
#include "legmotion/verdict/walk_checks.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::readable_repr;
using legmotion_python::keyword_fields;

namespace {

Eigen::Isometry3d to_isometry(const Eigen::Matrix4d& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = m.topLeftCorner<3, 3>();
  T.translation() = m.topRightCorner<3, 1>();
  return T;
}
Eigen::Matrix4d to_matrix(const Eigen::Isometry3d& T) { return T.matrix(); }

nb::object json_number(double v) {
  if (!std::isfinite(v)) return nb::none();  // JSON has no inf / nan
  return nb::float_(v);
}

nb::dict check_dict(const CheckResult& c) {
  nb::dict d;
  d["name"] = c.name;
  d["value"] = json_number(c.value);
  d["limit"] = json_number(c.limit);
  d["passed"] = c.passed;
  d["enforced"] = c.enforced;
  if (!c.passed) d["message"] = c.message;
  return d;
}

}  // namespace

void expose_walk_checks(nb::module_& m) {
  nb::class_<CheckLimits>(m, "CheckLimits", "Thresholds of the walk checks (defaults: shared/tools/check_run.py).")
      .def(keyword_fields())
      .def_rw("joint_position", &CheckLimits::joint_position)
      .def_rw("joint_velocity_ratio", &CheckLimits::joint_velocity_ratio)
      .def_rw("distance_tolerance", &CheckLimits::distance_tolerance)
      .def_rw("slide", &CheckLimits::slide)
      .def_rw("slide_lever", &CheckLimits::slide_lever)
      .def_rw("ground", &CheckLimits::ground)
      .def_rw("landing_position", &CheckLimits::landing_position)
      .def_rw("landing_height", &CheckLimits::landing_height)
      .def_rw("landing_angle_deg", &CheckLimits::landing_angle_deg)
      .def_rw("kinematic_mismatch", &CheckLimits::kinematic_mismatch)
      .def_rw("zmp_error", &CheckLimits::zmp_error)
      .def_rw("zmp_percentile", &CheckLimits::zmp_percentile)
      .def_rw("zmp_support_margin", &CheckLimits::zmp_support_margin)
      .def_rw("zmp_edge_samples", &CheckLimits::zmp_edge_samples)
      .def_rw("gravity", &CheckLimits::gravity)
      .def_rw("expect_collision", &CheckLimits::expect_collision)
      .def("validate", &CheckLimits::validate);

  nb::enum_<SupportLabel>(m, "SupportLabel")
      .value("Left", SupportLabel::Left)
      .value("Right", SupportLabel::Right)
      .value("Double", SupportLabel::Double)
      .def_prop_ro("word", [](SupportLabel s) { return std::string(to_string(s)); },
                   "as in trajectory.csv's support column: left, right or double");
  m.def("support_label", &support_label, nb::arg("out"), nb::arg("plan"),
        "The support column of a row: in single support the foot that does not swing, else Double.");

  nb::class_<CycleChecks>(m, "CycleChecks", "What the walk checks know after a row (WalkChecks.last()).")
      .def(readable_repr())
      .def_ro("row", &CycleChecks::row)
      .def_ro("t", &CycleChecks::t)
      .def_ro("support", &CycleChecks::support)
      .def_ro("min_distance", &CycleChecks::min_distance)
      .def_ro("lowest_corner", &CycleChecks::lowest_corner)
      .def_ro("slide", &CycleChecks::slide)
      .def_ro("joint_limit_violation", &CycleChecks::joint_limit_violation)
      .def_ro("velocity_ratio", &CycleChecks::velocity_ratio)
      .def_ro("kinematic_mismatch", &CycleChecks::kinematic_mismatch)
      .def_ro("landed", &CycleChecks::landed)
      .def_ro("zmp_row", &CycleChecks::zmp_row)
      .def_ro("zmp", &CycleChecks::zmp)
      .def_ro("zmp_error", &CycleChecks::zmp_error)
      .def_ro("zmp_outside", &CycleChecks::zmp_outside);

  nb::class_<CheckResult>(m, "CheckResult")
      .def_ro("name", &CheckResult::name)
      .def_ro("value", &CheckResult::value)
      .def_ro("limit", &CheckResult::limit)
      .def_ro("passed", &CheckResult::passed)
      .def_ro("enforced", &CheckResult::enforced)
      .def_ro("message", &CheckResult::message)
      .def("as_dict", &check_dict, "name, value, limit, passed, enforced (+ message when failed); inf/nan as None")
      .def("__repr__", [](const CheckResult& c) {
        auto num = [](double v) {  // 6 significant digits: 1.2e-05, not 0.000012
          char buf[32];
          std::snprintf(buf, sizeof buf, "%.6g", v);
          return std::string(buf);
        };
        return "CheckResult(" + c.name + ", value=" + num(c.value) + ", limit=" + num(c.limit) +
               (c.passed ? ", passed" : ", FAILED") + (c.enforced ? "" : ", not enforced") + ")";
      });

  nb::class_<WalkVerdict>(m, "WalkVerdict")
      .def(readable_repr())
      .def_ro("checks", &WalkVerdict::checks)
      .def_ro("completed", &WalkVerdict::completed)
      .def_ro("success", &WalkVerdict::success)
      .def_ro("expectation_met", &WalkVerdict::expectation_met)
      .def_ro("failure", &WalkVerdict::failure)
      .def_ro("min_distance_time", &WalkVerdict::min_distance_time)
      .def_ro("zmp_error_max", &WalkVerdict::zmp_error_max)
      .def_ro("zmp_samples", &WalkVerdict::zmp_samples)
      .def("check", &WalkVerdict::check, nb::arg("name"), nb::rv_policy::reference_internal)
      .def("as_dict", [](const WalkVerdict& v) {
        nb::list checks;
        for (const auto& c : v.checks) checks.append(check_dict(c));
        nb::dict d;
        d["success"] = v.success;
        d["failure"] = v.failure.empty() ? nb::none() : nb::object(nb::str(v.failure.c_str()));
        d["completed"] = v.completed;
        d["expectation_met"] = v.expectation_met;
        d["checks"] = checks;
        return d;
      }, "success, failure (None when empty), completed, expectation_met, checks (list of dicts)");

  nb::class_<WalkChecks>(m, "WalkChecks",
                         "Every check of shared/tools/check_run.py, in-process, fed one CycleOutput per row.")
      .def(nb::init<const RobotConfig&, double, double, const CheckLimits&, std::size_t, std::size_t>(),
           nb::arg("robot"), nb::arg("control_period"), nb::arg("safety_distance"),
           nb::arg("limits") = CheckLimits(), nb::arg("max_rows") = 1 << 15, nb::arg("max_landings") = 4096)
      .def("reserve", &WalkChecks::reserve, nb::arg("rows"))
      .def("add", nb::overload_cast<const CycleOutput&, SupportLabel>(&WalkChecks::add), nb::arg("out"),
           nb::arg("support"))
      .def("add", nb::overload_cast<const CycleOutput&, const FootstepPlan&>(&WalkChecks::add), nb::arg("out"),
           nb::arg("plan"))
      .def(
          "add_row",
          [](WalkChecks& w, double t, SupportLabel support, const Vector12& q, const Eigen::Matrix4d& waist,
             const Eigen::Matrix4d& left_sole, const Eigen::Matrix4d& right_sole, const Eigen::Vector2d& zmp_ref) {
            CycleOutput o;
            o.t = t;
            o.q = q;
            o.waist = to_isometry(waist);
            o.sole[0] = to_isometry(left_sole);
            o.sole[1] = to_isometry(right_sole);
            o.zmp_ref = zmp_ref;
            o.double_support = support == SupportLabel::Double;
            o.support = support == SupportLabel::Right ? Side::Right : Side::Left;
            w.add(o, support);
          },
          nb::arg("t"), nb::arg("support"), nb::arg("q"), nb::arg("waist"), nb::arg("left_sole"),
          nb::arg("right_sole"), nb::arg("zmp_ref"),
          "Adds a row from its values (world poses as 4x4 matrices), e.g. replayed from a trajectory.csv.")
      .def("clear", &WalkChecks::clear)
      .def("rows", &WalkChecks::rows)
      .def("last", &WalkChecks::last, nb::rv_policy::reference_internal)
      .def("zmp", [](const WalkChecks& w) { return Eigen::MatrixX2d(w.zmp()); },
           "Multi-body ZMP of every row so far, (rows, 2) [m] (trajectory.csv's zmp_x, zmp_y).")
      .def("zmp_outside", [](const WalkChecks& w) { return Eigen::VectorXd(w.zmp_outside()); },
           "Per row, the signed distance of the multi-body ZMP outside the support polygon [m] (negative "
           "inside), final up to rows() - 4.")
      .def("verdict",
           nb::overload_cast<const std::vector<RealizedFootstep>&, const std::string&>(&WalkChecks::verdict, nb::const_),
           nb::arg("footprints"), nb::arg("stop_reason") = "")
      .def("verdict",
           nb::overload_cast<const std::vector<RealizedFootstep>&, const std::string&, const CheckLimits&>(
               &WalkChecks::verdict, nb::const_),
           nb::arg("footprints"), nb::arg("stop_reason"), nb::arg("limits"))
      .def_prop_ro("limits", &WalkChecks::limits)
      .def_prop_ro("safety_distance", &WalkChecks::safety_distance)
      .def_prop_ro("control_period", &WalkChecks::control_period)
      .def_prop_ro("model", &WalkChecks::model, nb::rv_policy::reference_internal);

  nb::class_<CentroidalMomentum>(m, "CentroidalMomentum")
      .def(readable_repr())
      .def_ro("com", &CentroidalMomentum::com)
      .def_ro("linear", &CentroidalMomentum::linear)
      .def_ro("angular", &CentroidalMomentum::angular);

  nb::class_<WholeBodyModel>(m, "WholeBodyModel",
                             "Free-flyer model of the URDF, non-leg joints locked (as check_run.py builds it).")
      .def(nb::init<const RobotConfig&>(), nb::arg("config"))
      .def("total_mass", &WholeBodyModel::total_mass)
      .def("n_spheres", &WholeBodyModel::n_spheres)
      .def("lower_limits", &WholeBodyModel::lower_limits)
      .def("upper_limits", &WholeBodyModel::upper_limits)
      .def("velocity_limits", &WholeBodyModel::velocity_limits)
      .def(
          "frames",
          [](const WholeBodyModel& w, const Eigen::Matrix4d& waist, const Vector12& q) {
            WholeBodyFrames f;
            f.resize(w.n_spheres());
            w.frames(to_isometry(waist), q, f);
            return nb::make_tuple(to_matrix(f.sole[0]), to_matrix(f.sole[1]), Eigen::Matrix3Xd(f.sphere_centers));
          },
          nb::arg("waist"), nb::arg("q"), "(left sole 4x4, right sole 4x4, sphere centres 3xN), world")
      .def(
          "velocity_between",
          [](const WholeBodyModel& w, const Eigen::Matrix4d& wa, const Vector12& qa, const Eigen::Matrix4d& wb,
             const Vector12& qb, double dt) { return w.velocity_between(to_isometry(wa), qa, to_isometry(wb), qb, dt); },
          nb::arg("waist_a"), nb::arg("q_a"), nb::arg("waist_b"), nb::arg("q_b"), nb::arg("dt"))
      .def(
          "centroidal_momentum",
          [](const WholeBodyModel& w, const Eigen::Matrix4d& waist, const Vector12& q, const Vector18& v) {
            return w.centroidal_momentum(to_isometry(waist), q, v);
          },
          nb::arg("waist"), nb::arg("q"), nb::arg("v"))
      .def(
          "com", [](const WholeBodyModel& w, const Eigen::Matrix4d& waist, const Vector12& q) { return w.com(to_isometry(waist), q); },
          nb::arg("waist"), nb::arg("q"));
}
