#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>

#include "legmotion/common.hpp"

namespace nb = nanobind;
using namespace legmotion;

void expose_common(nb::module_& m) {
  nb::enum_<Side>(m, "Side")
      .value("Left", Side::Left)
      .value("Right", Side::Right);
  m.def("other", &other, "The other leg.");

  nb::class_<Pose2>(m, "Pose2", "A pose on the ground: x, y [m], yaw [rad], world frame.")
      .def(nb::init<>())
      .def("__init__", [](Pose2* p, double x, double y, double yaw) { new (p) Pose2{x, y, yaw}; },
           nb::arg("x"), nb::arg("y"), nb::arg("yaw") = 0.0)
      .def_rw("x", &Pose2::x)
      .def_rw("y", &Pose2::y)
      .def_rw("yaw", &Pose2::yaw)
      .def("__repr__", [](const Pose2& p) {
        return "Pose2(x=" + std::to_string(p.x) + ", y=" + std::to_string(p.y) +
               ", yaw=" + std::to_string(p.yaw) + ")";
      });

  // InvalidArgument reaches Python as ValueError; its message starts with the field name.
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}
