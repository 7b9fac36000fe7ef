#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>

#include "legmotion/cog/cog_generator.hpp"
#include "legmotion/cog/preview_control.hpp"
#include "legmotion/cog/zmp_reference.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::keyword_fields;
using legmotion_python::readable_repr;

void expose_cog_generator(nb::module_& m) {
  nb::class_<CogSettings>(m, "CogSettings",
                          "Settings of the COG pattern generator (cart-table preview control).")
      .def(readable_repr())
      .def("__init__",
           [](CogSettings* s, double control_period, double com_height, double gravity,
              double preview_horizon, double weight_zmp, double weight_input) {
             new (s) CogSettings{control_period, com_height, gravity, preview_horizon, weight_zmp,
                                 weight_input};
           },
           nb::arg("control_period") = CogSettings{}.control_period,
           nb::arg("com_height") = CogSettings{}.com_height,
           nb::arg("gravity") = CogSettings{}.gravity,
           nb::arg("preview_horizon") = CogSettings{}.preview_horizon,
           nb::arg("weight_zmp") = CogSettings{}.weight_zmp,
           nb::arg("weight_input") = CogSettings{}.weight_input)
      .def_rw("control_period", &CogSettings::control_period, "dt [s]")
      .def_rw("com_height", &CogSettings::com_height, "z_c [m]")
      .def_rw("gravity", &CogSettings::gravity, "g [m/s^2]")
      .def_rw("preview_horizon", &CogSettings::preview_horizon, "[s]")
      .def_rw("weight_zmp", &CogSettings::weight_zmp, "Q_e, weight of the ZMP error")
      .def_rw("weight_input", &CogSettings::weight_input, "R, weight of the jerk increment")
      .def("validate", &CogSettings::validate);

  nb::class_<CogState>(m, "CogState", "COG [m, m/s, m/s^2] and the ZMPs of one cycle (world).")
      .def(readable_repr())
      .def_prop_ro("position", [](const CogState& s) { return Eigen::Vector3d(s.position); })
      .def_prop_ro("velocity", [](const CogState& s) { return Eigen::Vector3d(s.velocity); })
      .def_prop_ro("acceleration",
                   [](const CogState& s) { return Eigen::Vector3d(s.acceleration); })
      .def_prop_ro("zmp_ref", [](const CogState& s) { return Eigen::Vector2d(s.zmp_ref); })
      .def_prop_ro("zmp_plan", [](const CogState& s) { return Eigen::Vector2d(s.zmp_plan); });

  nb::class_<WaistReference>(m, "WaistReference", "Waist position [m], velocity, yaw [rad].")
      .def(readable_repr())
      .def_prop_ro("position", [](const WaistReference& w) { return Eigen::Vector3d(w.position); })
      .def_prop_ro("velocity", [](const WaistReference& w) { return Eigen::Vector3d(w.velocity); })
      .def_ro("yaw", &WaistReference::yaw)
      .def_ro("yaw_rate", &WaistReference::yaw_rate);

  nb::class_<ZmpReference>(m, "ZmpReference", "The ZMP planned from a FootstepPlan (zmp_plan).")
      .def(nb::init<const FootstepPlan*>(), nb::arg("plan"), nb::keep_alive<1, 2>())
      .def(
          "__init__",
          [](ZmpReference* self, const FootstepPlan* plan, const Eigen::Vector2d& left, const Eigen::Vector2d& right) {
            ZmpPoints p;
            p.point[0] = left;
            p.point[1] = right;
            new (self) ZmpReference(plan, p);
          },
          nb::arg("plan"), nb::arg("left_point"), nb::arg("right_point"), nb::keep_alive<1, 2>(),
          "Each foot's ZMP point in its sole frame (RobotConfig.zmp_point_of).")
      .def("point_of", &ZmpReference::point_of, nb::arg("sole"), nb::arg("side"))
      .def("at", &ZmpReference::at, nb::arg("t"))
      .def("start_center", &ZmpReference::start_center)
      .def("final_center", &ZmpReference::final_center)
      .def("support_position", &ZmpReference::support_position, nb::arg("step"))
      .def_static("transfer_profile", &ZmpReference::transfer_profile, nb::arg("tau"));

  nb::class_<PreviewControl>(m, "PreviewControl", "Cart-table preview control (Kajita 2003).")
      .def(nb::init<const CogSettings&>(), nb::arg("settings"))
      .def("reset", &PreviewControl::reset, nb::arg("position"), nb::arg("reference"))
      .def("update", &PreviewControl::update, nb::arg("newest_reference"))
      .def("reference", &PreviewControl::reference, nb::arg("j"))
      .def("set_reference", &PreviewControl::set_reference, nb::arg("j"), nb::arg("p"))
      .def_prop_ro("state", [](const PreviewControl& p) { return Eigen::Matrix<double, 3, 2>(p.state()); })
      .def("zmp", &PreviewControl::zmp)
      .def_prop_ro("input", [](const PreviewControl& p) { return Eigen::Vector2d(p.input()); })
      .def_prop_ro("settings", [](const PreviewControl& p) { return p.settings(); })
      .def_prop_ro("preview_length", &PreviewControl::preview_length)
      .def_prop_ro("A", [](const PreviewControl& p) { return Eigen::Matrix3d(p.A()); })
      .def_prop_ro("B", [](const PreviewControl& p) { return Eigen::Vector3d(p.B()); })
      .def_prop_ro("C", [](const PreviewControl& p) { return Eigen::RowVector3d(p.C()); })
      .def_prop_ro("augmented_A", [](const PreviewControl& p) { return Eigen::Matrix4d(p.augmented_A()); })
      .def_prop_ro("augmented_B", [](const PreviewControl& p) { return Eigen::Vector4d(p.augmented_B()); })
      .def_prop_ro("augmented_Q", [](const PreviewControl& p) { return Eigen::Matrix4d(p.augmented_Q()); })
      .def_prop_ro("riccati_solution",
                   [](const PreviewControl& p) { return Eigen::Matrix4d(p.riccati_solution()); })
      .def_prop_ro("closed_loop", [](const PreviewControl& p) { return Eigen::Matrix4d(p.closed_loop()); })
      .def_prop_ro("integral_gain", &PreviewControl::integral_gain)
      .def_prop_ro("state_gain", [](const PreviewControl& p) { return Eigen::RowVector3d(p.state_gain()); })
      .def_prop_ro("preview_gains",
                   [](const PreviewControl& p) { return Eigen::VectorXd(p.preview_gains()); });

  nb::class_<CogGenerator>(m, "CogGenerator",
                           "COG pattern generator of Fig. 2: COG, zmp_ref, zmp_plan and the waist "
                           "reference, one control period per update(). The plan is held by "
                           "reference: change it, then call notify_plan_changed().")
      .def(nb::init<const FootstepPlan*, const CogSettings&, const Eigen::Vector3d&,
                    const Eigen::Vector3d&, double>(),
           nb::arg("plan"), nb::arg("settings"), nb::arg("initial_com"), nb::arg("waist_offset"),
           nb::arg("initial_waist_yaw"), nb::keep_alive<1, 2>())
      .def("notify_plan_changed", &CogGenerator::notify_plan_changed)
      .def("update", &CogGenerator::update)
      .def("shift_toward", &CogGenerator::shift_toward, nb::arg("com"), nb::arg("com_velocity"),
           nb::arg("time_constant"))
      .def("time", &CogGenerator::time)
      .def("cycle", &CogGenerator::cycle)
      .def("state", &CogGenerator::state, nb::rv_policy::copy)
      .def("waist", &CogGenerator::waist, nb::rv_policy::copy)
      .def_prop_ro("settings", [](const CogGenerator& g) { return g.settings(); })
      .def_prop_ro("zmp_reference", &CogGenerator::zmp_reference, nb::rv_policy::reference_internal)
      .def_prop_ro("preview_control", &CogGenerator::preview_control,
                   nb::rv_policy::reference_internal);
}
