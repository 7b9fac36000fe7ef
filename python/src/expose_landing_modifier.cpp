#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>

#include "legmotion/landing/landing_modifier.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::keyword_fields;
using legmotion_python::readable_repr;

void expose_landing_modifier(nb::module_& m) {
  nb::class_<OverlapResult>(m, "OverlapResult")
      .def(keyword_fields())
      .def_rw("modified", &OverlapResult::modified)
      .def_prop_ro("translation", [](const OverlapResult& r) -> Eigen::Vector2d { return r.translation; })
      .def_rw("landing", &OverlapResult::landing);

  m.attr("kOverlapEpsilon") = kOverlapEpsilon;
  m.def("resolve_overlap",
        nb::overload_cast<const Pose2&, const Pose2&, const ConvexPolygon&, double>(&resolve_overlap),
        nb::arg("support_sole"), nb::arg("landing"), nb::arg("sole_polygon"), nb::arg("foot_margin"),
        "Section V-A: moves the landing out of the support sole by the minimum translation.");
  m.def("resolve_overlap",
        nb::overload_cast<const Pose2&, const Pose2&, const ConvexPolygon&, double, Side>(&resolve_overlap),
        nb::arg("support_sole"), nb::arg("landing"), nb::arg("sole_polygon"), nb::arg("foot_margin"),
        nb::arg("swing_side"),
        "Section V-A without crossing the legs: the minimum translation that does not push the landing "
        "across the support leg.");
  m.def("resolve_overlap",
        nb::overload_cast<const Pose2&, const Pose2&, const ConvexPolygon&, const ConvexPolygon&, double>(
            &resolve_overlap),
        nb::arg("support_sole"), nb::arg("landing"), nb::arg("support_polygon"), nb::arg("swing_polygon"),
        nb::arg("foot_margin"), "Section V-A with each foot's own sole outline.");
  m.def("resolve_overlap",
        nb::overload_cast<const Pose2&, const Pose2&, const ConvexPolygon&, const ConvexPolygon&, double, Side>(
            &resolve_overlap),
        nb::arg("support_sole"), nb::arg("landing"), nb::arg("support_polygon"), nb::arg("swing_polygon"),
        nb::arg("foot_margin"), nb::arg("swing_side"),
        "Section V-A without crossing the legs, with each foot's own sole outline.");
  m.attr("kCrossingCosine") = kCrossingCosine;
  m.def("apply_relaxation_feedback", &apply_relaxation_feedback, nb::arg("landing"),
        nb::arg("support_yaw"), nb::arg("e_xy"), nb::arg("dt"),
        "Eq. (10)-(11): landing - R_z(support_yaw) [e_x, e_y] dt.");
  m.def("resolve_plan_overlaps",
        nb::overload_cast<FootstepPlan&, const ConvexPolygon&, double>(&resolve_plan_overlaps), nb::arg("plan"),
        nb::arg("sole_polygon"), nb::arg("foot_margin"),
        "Section V-A on every footstep of a plan; returns the count moved.");
  m.def("resolve_plan_overlaps",
        nb::overload_cast<FootstepPlan&, const ConvexPolygon&, const ConvexPolygon&, double>(&resolve_plan_overlaps),
        nb::arg("plan"), nb::arg("left_sole"), nb::arg("right_sole"), nb::arg("foot_margin"),
        "Section V-A on every footstep of a plan, each foot with its own outline; returns the count moved.");
}
