#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>

#include "legmotion/control/base_estimator.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::keyword_fields;

namespace {
Eigen::Vector4d xyzw(const Eigen::Quaterniond& q) { return Eigen::Vector4d(q.x(), q.y(), q.z(), q.w()); }
}  // namespace

void expose_base_estimator(nb::module_& m) {
  nb::class_<BaseEstimatorSettings>(m, "BaseEstimatorSettings", "Complementary filter gains.")
      .def(keyword_fields())
      .def_rw("tilt_gain", &BaseEstimatorSettings::tilt_gain, "k_P [1/s]")
      .def_rw("bias_gain", &BaseEstimatorSettings::bias_gain, "k_I [1/s^2]")
      .def_rw("gravity", &BaseEstimatorSettings::gravity)
      .def_rw("gate_acceleration", &BaseEstimatorSettings::gate_acceleration, "[m/s^2]")
      .def("validate", &BaseEstimatorSettings::validate);

  nb::class_<BaseEstimator>(m, "BaseEstimator", "Waist orientation from the IMU (Mahony filter).")
      .def(nb::init<const BaseEstimatorSettings&>(), nb::arg("settings") = BaseEstimatorSettings{})
      .def("reset", [](BaseEstimator& e, const Eigen::Vector4d& q, const Eigen::Vector3d& b) {
        e.reset(Eigen::Quaterniond(q[3], q[0], q[1], q[2]), b);
      }, nb::arg("orientation_xyzw"), nb::arg("bias") = Eigen::Vector3d::Zero().eval())
      .def("reset_from_accelerometer", &BaseEstimator::reset_from_accelerometer, nb::arg("accelerometer"),
           nb::arg("yaw"))
      .def("calibrate", &BaseEstimator::calibrate, nb::arg("gyro"), nb::arg("accelerometer"), nb::arg("yaw"))
      .def("calibration_samples", &BaseEstimator::calibration_samples)
      .def("update", &BaseEstimator::update, nb::arg("gyro"), nb::arg("accelerometer"),
           nb::arg("planned_acceleration"), nb::arg("dt"))
      .def_prop_ro("orientation", [](const BaseEstimator& e) { return xyzw(e.orientation()); }, "x y z w")
      .def_prop_ro("gyro_bias", [](const BaseEstimator& e) { return Eigen::Vector3d(e.gyro_bias()); })
      .def_prop_ro("angular_velocity", [](const BaseEstimator& e) { return Eigen::Vector3d(e.angular_velocity()); })
      .def("tilt", &BaseEstimator::tilt)
      .def("roll_pitch", &BaseEstimator::roll_pitch);
}
