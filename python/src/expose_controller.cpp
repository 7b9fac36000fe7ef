#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>
#include <nanobind/trampoline.h>

#include "legmotion/control/controller.hpp"
#include "legmotion/pattern_generator.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::readable_repr;

namespace {
// A controller written in Python: subclass legmotion.Controller and define compute(input, out).
struct PyController : Controller {
  NB_TRAMPOLINE(Controller, 1);
  // `out` is passed by reference (the Python method writes into the loop's corrections).
  void compute(const ControllerInput& in, GeneratorCorrections& out) override {
    constexpr uint64_t nb_hash = nb::detail::str_hash("compute");
    nb::detail::ticket nb_ticket(nb_trampoline, "compute", nb_hash, true);
    nb_trampoline.base().attr(nb_ticket.key)(nb::cast(&in, nb::rv_policy::reference),
                                             nb::cast(&out, nb::rv_policy::reference));
  }
  const char* name() const override { return "python"; }
};
}  // namespace

void expose_controller(nb::module_& m) {
  nb::class_<StateEstimate>(m, "StateEstimate", "The state estimated from one cycle's readings.")
      .def(readable_repr())
      .def_ro("t", &StateEstimate::t)
      .def_prop_ro("base_orientation", [](const StateEstimate& s) {
        return Eigen::Vector4d(s.base_orientation.x(), s.base_orientation.y(), s.base_orientation.z(),
                               s.base_orientation.w());
      }, "x y z w")
      .def_ro("base_angular_velocity", &StateEstimate::base_angular_velocity)
      .def_ro("gyro_bias", &StateEstimate::gyro_bias)
      .def_ro("base_tilt", &StateEstimate::base_tilt)
      .def_ro("contacts", &StateEstimate::contacts);

  nb::class_<ControllerInput>(m, "ControllerInput")
      .def(readable_repr())
      .def_prop_ro("sensors", [](const ControllerInput& i) { return i.sensors; }, nb::rv_policy::reference)
      .def_prop_ro("estimate", [](const ControllerInput& i) { return i.estimate; }, nb::rv_policy::reference)
      .def_prop_ro("reference", [](const ControllerInput& i) { return i.reference; }, nb::rv_policy::reference)
      .def_prop_ro("command", [](const ControllerInput& i) { return i.command; }, nb::rv_policy::reference);

  nb::class_<Controller, PyController>(m, "Controller", "Between generator and servos: compute(input, out).")
      .def(nb::init<>())
      .def("compute", &Controller::compute, nb::arg("input"), nb::arg("out"))
      .def("name", [](const Controller& c) { return std::string(c.name()); });

  nb::class_<PassThroughController, Controller>(m, "PassThroughController", "No corrections.")
      .def(nb::init<>());
}
