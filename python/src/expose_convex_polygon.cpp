#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>

#include <string>

#include "legmotion/geometry/convex_polygon.hpp"

namespace nb = nanobind;
using namespace legmotion;

namespace {

using PointsXY = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

PointsXY vertices_of(const ConvexPolygon& p) {
  PointsXY v(p.size(), 2);
  for (int i = 0; i < p.size(); ++i) v.row(i) = p.vertex(i).transpose();
  return v;
}

}  // namespace

void expose_convex_polygon(nb::module_& m) {
  nb::class_<ConvexPolygon>(m, "ConvexPolygon",
                            "Convex polygon, counter-clockwise vertices (at most 32).")
      .def(nb::init<>())
      .def_static(
          "from_points",
          [](const Eigen::Matrix<double, Eigen::Dynamic, 2>& points) {
            std::vector<Eigen::Vector2d> pts(static_cast<std::size_t>(points.rows()));
            for (Eigen::Index i = 0; i < points.rows(); ++i) pts[static_cast<std::size_t>(i)] = points.row(i).transpose();
            return ConvexPolygon::from_points(pts);
          },
          nb::arg("points"), "Convex hull of an (N, 2) array of points.")
      .def_static("rectangle", &ConvexPolygon::rectangle, nb::arg("x_min"), nb::arg("x_max"),
                  nb::arg("y_min"), nb::arg("y_max"))
      .def_prop_ro("vertices", &vertices_of, "(N, 2) array of the CCW vertices.")
      .def("size", &ConvexPolygon::size)
      .def("__len__", &ConvexPolygon::size)
      .def("vertex", [](const ConvexPolygon& p, int i) -> Eigen::Vector2d {
        if (i < 0 || i >= p.size()) throw nb::index_error();
        return p.vertex(i);
      })
      .def("edge_normal", &ConvexPolygon::edge_normal, nb::arg("i"))
      .def("transformed", &ConvexPolygon::transformed, nb::arg("pose"))
      .def("inverted", &ConvexPolygon::inverted)
      .def("grown", &ConvexPolygon::grown, nb::arg("margin"))
      .def("contains", &ConvexPolygon::contains, nb::arg("p"))
      .def("contains_strictly", &ConvexPolygon::contains_strictly, nb::arg("p"),
           nb::arg("tolerance") = 0.0)
      .def("closest_boundary_point", &ConvexPolygon::closest_boundary_point, nb::arg("p"))
      .def("closest_edge", &ConvexPolygon::closest_edge, nb::arg("p"))
      .def("signed_distance", &ConvexPolygon::signed_distance, nb::arg("p"))
      .def("segment_crosses_interior", &ConvexPolygon::segment_crosses_interior, nb::arg("a"),
           nb::arg("b"), nb::arg("tolerance") = 1e-9)
      .def("area", &ConvexPolygon::area)
      .def("perimeter", &ConvexPolygon::perimeter)
      .def("__repr__", [](const ConvexPolygon& p) {
        std::string s = "ConvexPolygon([";
        for (int i = 0; i < p.size(); ++i) {
          if (i) s += ", ";
          s += "(" + std::to_string(p.vertex(i).x()) + ", " + std::to_string(p.vertex(i).y()) + ")";
        }
        return s + "])";
      });

  m.def("minkowski_sum", &minkowski_sum, nb::arg("a"), nb::arg("b"),
        "{p + q | p in a, q in b}.");
}
