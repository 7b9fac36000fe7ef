#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/pair.h>

#include <utility>

#include "legmotion/swing/hoff_arbib.hpp"
#include "legmotion/swing/swing_path.hpp"
#include "legmotion/swing/swing_trajectory.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::keyword_fields;
using legmotion_python::readable_repr;

namespace {

using PointsXY = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

PointsXY vertices_of(const SwingPath& p) {
  PointsXY v(p.size(), 2);
  for (int i = 0; i < p.size(); ++i) v.row(i) = p.vertex(i).transpose();
  return v;
}

}  // namespace

void expose_swing_trajectory(nb::module_& m) {
  // swing_path.hpp
  nb::class_<SwingPath>(m, "SwingPath", "Polyline of a swing path (fixed capacity).")
      .def(nb::init<>())
      .def_static(
          "from_points",
          [](const Eigen::Matrix<double, Eigen::Dynamic, 2>& points) {
            SwingPath p;
            for (Eigen::Index i = 0; i < points.rows(); ++i) p.push_back(points.row(i).transpose());
            return p;
          },
          nb::arg("points"))
      .def_prop_ro("vertices", &vertices_of, "(N, 2) array of the vertices.")
      .def("size", &SwingPath::size)
      .def("__len__", &SwingPath::size)
      .def("length", &SwingPath::length)
      .def("divide", &SwingPath::divide, nb::arg("ratio"), "Divide(path, ratio) of Algorithm 1.")
      .def("crosses_half_line", &SwingPath::crosses_half_line, nb::arg("origin"),
           nb::arg("direction"));

  m.def(
      "shortest_paths",
      [](const ConvexPolygon& region, const Eigen::Vector2d& start, const Eigen::Vector2d& goal) {
        std::pair<SwingPath, SwingPath> out;
        shortest_paths(region, start, goal, out.first, out.second);
        return out;
      },
      nb::arg("region"), nb::arg("start"), nb::arg("goal"),
      "The two shortest paths around the region: (counter-clockwise, clockwise).");
  m.def("choose_path", &choose_path, nb::arg("a"), nb::arg("b"), nb::arg("half_line_origin"),
        nb::arg("half_line_direction"));
  m.def("outside_direction", &outside_direction, nb::arg("support_side"), nb::arg("support_sole"));
  m.def("forbidden_region",
        nb::overload_cast<const Pose2&, double, const ConvexPolygon&, double>(&forbidden_region),
        nb::arg("support_sole"), nb::arg("swing_yaw"), nb::arg("sole_polygon"), nb::arg("margin"));
  m.def("forbidden_region",
        nb::overload_cast<const Pose2&, double, const ConvexPolygon&, const ConvexPolygon&, double>(
            &forbidden_region),
        nb::arg("support_sole"), nb::arg("swing_yaw"), nb::arg("support_polygon"), nb::arg("swing_polygon"),
        nb::arg("margin"));

  // hoff_arbib.hpp: functions return the new state instead of updating in place.
  nb::class_<HoffArbibState>(m, "HoffArbibState")
      .def(readable_repr())
      .def(nb::init<>())
      .def("__init__", [](HoffArbibState* s, double x, double v, double a) { new (s) HoffArbibState{x, v, a}; },
           nb::arg("x"), nb::arg("v") = 0.0, nb::arg("a") = 0.0)
      .def_rw("x", &HoffArbibState::x)
      .def_rw("v", &HoffArbibState::v)
      .def_rw("a", &HoffArbibState::a);
  m.def(
      "hoff_arbib_step",
      [](double t_remain, double goal, double dt, HoffArbibState s) {
        hoff_arbib_step(t_remain, goal, dt, s);
        return s;
      },
      nb::arg("t_remain"), nb::arg("goal"), nb::arg("dt"), nb::arg("state"));
  m.def(
      "hoff_arbib_euler_step",
      [](double t_remain, double goal, double dt, HoffArbibState s) {
        hoff_arbib_euler_step(t_remain, goal, dt, s);
        return s;
      },
      nb::arg("t_remain"), nb::arg("goal"), nb::arg("dt"), nb::arg("state"));
  m.def("hoff_arbib_jerk", &hoff_arbib_jerk, nb::arg("t_remain"), nb::arg("goal"), nb::arg("state"));
  m.def("hoff_arbib_jerk_bound", &hoff_arbib_jerk_bound, nb::arg("t_remain"), nb::arg("goal"),
        nb::arg("dt"), nb::arg("state"));

  // swing_trajectory.hpp
  nb::enum_<SwingPlanner>(m, "SwingPlanner")
      .value("Minkowski", SwingPlanner::Minkowski)
      .value("Straight", SwingPlanner::Straight);

  nb::class_<SwingSettings>(m, "SwingSettings")
      .def(keyword_fields())
      .def_rw("control_period", &SwingSettings::control_period)
      .def_rw("t_offset_ratio", &SwingSettings::t_offset_ratio)
      .def_rw("freeze_window_ratio", &SwingSettings::freeze_window_ratio)
      .def_rw("foot_margin", &SwingSettings::foot_margin)
      .def_rw("planner", &SwingSettings::planner)
      .def("validate", &SwingSettings::validate);

  nb::class_<SwingReference>(m, "SwingReference", "Swing sole origin reference, world frame.")
      .def(readable_repr())
      .def(nb::init<>())
      .def_prop_ro("position", [](const SwingReference& r) -> Eigen::Vector3d { return r.position; })
      .def_prop_ro("velocity", [](const SwingReference& r) -> Eigen::Vector3d { return r.velocity; })
      .def_prop_ro("acceleration",
                   [](const SwingReference& r) -> Eigen::Vector3d { return r.acceleration; })
      .def_ro("yaw", &SwingReference::yaw)
      .def_ro("yaw_rate", &SwingReference::yaw_rate)
      .def_ro("yaw_acc", &SwingReference::yaw_acc);

  nb::class_<SwingTrajectory>(m, "SwingTrajectory")
      .def(nb::init<const ConvexPolygon&, const SwingSettings&>(), nb::arg("sole_polygon"),
           nb::arg("settings") = SwingSettings{})
      .def(nb::init<const ConvexPolygon&, const ConvexPolygon&, const SwingSettings&>(), nb::arg("left_sole"),
           nb::arg("right_sole"), nb::arg("settings") = SwingSettings{})
      .def("start", &SwingTrajectory::start, nb::arg("swing_side"), nb::arg("support"),
           nb::arg("start"), nb::arg("landing"), nb::arg("duration"), nb::arg("step_height"))
      .def("set_landing", &SwingTrajectory::set_landing, nb::arg("landing"))
      .def("frozen", &SwingTrajectory::frozen)
      .def("update", [](SwingTrajectory& t) { return SwingReference(t.update()); },
           "Advances one control period; returns the reference at the new time.")
      .def("remaining", &SwingTrajectory::remaining)
      .def("phase", &SwingTrajectory::phase)
      .def("active", &SwingTrajectory::active)
      .def("finished", &SwingTrajectory::finished)
      .def("reference", [](const SwingTrajectory& t) { return SwingReference(t.reference()); })
      .def("settings", [](const SwingTrajectory& t) { return t.settings(); })
      .def("sole_polygon", [](const SwingTrajectory& t) { return t.sole_polygon(); })
      .def("sole_polygon_of", [](const SwingTrajectory& t, Side s) { return t.sole_polygon(s); }, nb::arg("side"))
      .def("swing_side", &SwingTrajectory::swing_side)
      .def("support", [](const SwingTrajectory& t) { return t.support(); })
      .def("landing", [](const SwingTrajectory& t) { return t.landing(); })
      .def("duration", &SwingTrajectory::duration)
      .def("t_offset", &SwingTrajectory::t_offset)
      .def("freeze_window", &SwingTrajectory::freeze_window)
      .def("forbidden_region", [](const SwingTrajectory& t) { return t.forbidden_region(); })
      .def("half_line_origin", [](const SwingTrajectory& t) -> Eigen::Vector2d { return t.half_line_origin(); })
      .def("half_line_direction",
           [](const SwingTrajectory& t) -> Eigen::Vector2d { return t.half_line_direction(); })
      .def("candidate_path", [](const SwingTrajectory& t, int i) { return t.candidate_path(i); },
           nb::arg("i"))
      .def("chosen_path", [](const SwingTrajectory& t) { return t.chosen_path(); })
      .def("chosen_index", &SwingTrajectory::chosen_index)
      .def("target", [](const SwingTrajectory& t) -> Eigen::Vector2d { return t.target(); })
      .def("horizon", &SwingTrajectory::horizon);
}
