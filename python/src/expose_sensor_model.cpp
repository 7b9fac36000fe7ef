#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>

#include "legmotion/control/sensor_model.hpp"
#include "expose_common.hpp"

namespace nb = nanobind;
using namespace legmotion;
using legmotion_python::keyword_fields;

void expose_sensor_model(nb::module_& m) {
  nb::class_<SensorNoiseSettings>(m, "SensorNoiseSettings", "Sensor noise, bias and quantization.")
      .def(keyword_fields())
      .def_rw("gyro_noise", &SensorNoiseSettings::gyro_noise, "[rad/s] std per sample")
      .def_rw("gyro_bias", &SensorNoiseSettings::gyro_bias, "[rad/s] constant")
      .def_rw("accelerometer_noise", &SensorNoiseSettings::accelerometer_noise, "[m/s^2]")
      .def_rw("force_noise", &SensorNoiseSettings::force_noise, "[N]")
      .def_rw("torque_noise", &SensorNoiseSettings::torque_noise, "[N m]")
      .def_rw("encoder_counts", &SensorNoiseSettings::encoder_counts, "per revolution; 0 off")
      .def_rw("seed", &SensorNoiseSettings::seed)
      .def_static("none", &SensorNoiseSettings::none)
      .def("validate", &SensorNoiseSettings::validate);

  nb::class_<SensorModel>(m, "SensorModel", "Adds noise, bias and quantization to exact readings.")
      .def(nb::init<const SensorNoiseSettings&>(), nb::arg("settings") = SensorNoiseSettings{})
      .def("apply", [](SensorModel& sm, const Sensors& truth) {
        Sensors out;
        sm.apply(truth, out);
        return out;
      }, nb::arg("truth"))
      .def_prop_ro("settings", &SensorModel::settings);
}
