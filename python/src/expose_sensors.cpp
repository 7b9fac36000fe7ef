#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>

#include "legmotion/control/sensors.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::readable_repr;
using legmotion_python::keyword_fields;

void expose_sensors(nb::module_& m) {
  nb::class_<Wrench>(m, "Wrench", "Force [N] and torque [N m] on the foot, sensor frame.")
      .def(keyword_fields())
      .def_rw("force", &Wrench::force)
      .def_rw("torque", &Wrench::torque);

  nb::class_<Sensors>(m, "Sensors", "One cycle's readings: encoders, waist IMU, ankle F/T.")
      .def(readable_repr())
      .def(nb::init<>())
      .def("__init__",
           [](Sensors* s, double t, const Vector12& q, const Eigen::Vector3d& gyro, const Eigen::Vector3d& acc,
              const Eigen::Matrix<double, 6, 1>& ft_left, const Eigen::Matrix<double, 6, 1>& ft_right) {
             new (s) Sensors();
             s->t = t;
             s->q = q;
             s->gyro = gyro;
             s->accelerometer = acc;
             s->ft[0].force = ft_left.head<3>();
             s->ft[0].torque = ft_left.tail<3>();
             s->ft[1].force = ft_right.head<3>();
             s->ft[1].torque = ft_right.tail<3>();
           },
           nb::arg("t"), nb::arg("q"), nb::arg("gyro"), nb::arg("accelerometer"), nb::arg("ft_left"),
           nb::arg("ft_right"))
      .def_rw("t", &Sensors::t)
      .def_rw("q", &Sensors::q)
      .def_rw("gyro", &Sensors::gyro)
      .def_rw("accelerometer", &Sensors::accelerometer)
      .def_prop_ro("ft_left", [](const Sensors& s) {
        Eigen::Matrix<double, 6, 1> w;
        w << s.ft[0].force, s.ft[0].torque;
        return w;
      })
      .def_prop_ro("ft_right", [](const Sensors& s) {
        Eigen::Matrix<double, 6, 1> w;
        w << s.ft[1].force, s.ft[1].torque;
        return w;
      });
}
