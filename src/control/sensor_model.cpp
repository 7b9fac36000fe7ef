// Simulated sensor imperfections (sensor_model.hpp).
#include "legmotion/control/sensor_model.hpp"

#include <cmath>

#include "legmotion/common.hpp"

namespace legmotion {

void SensorNoiseSettings::validate() const {
  auto nonneg = [](double v, const char* f) {
    if (!std::isfinite(v) || v < 0.0) throw InvalidArgument(f, "must be non-negative and finite");
  };
  nonneg(gyro_noise, "gyro_noise");
  nonneg(accelerometer_noise, "accelerometer_noise");
  nonneg(force_noise, "force_noise");
  nonneg(torque_noise, "torque_noise");
  nonneg(encoder_counts, "encoder_counts");
  if (!gyro_bias.allFinite()) throw InvalidArgument("gyro_bias", "must be finite");
}

SensorNoiseSettings SensorNoiseSettings::none() {
  SensorNoiseSettings s;
  s.gyro_noise = s.accelerometer_noise = s.force_noise = s.torque_noise = 0.0;
  s.gyro_bias.setZero();
  s.encoder_counts = 0.0;
  return s;
}

SensorModel::SensorModel(const SensorNoiseSettings& settings) : settings_(settings), rng_(settings.seed) {
  settings_.validate();
}

double SensorModel::normal(double sigma) { return sigma > 0.0 ? sigma * unit_(rng_) : 0.0; }

void SensorModel::apply(const Sensors& truth, Sensors& m) {
  const SensorNoiseSettings& s = settings_;
  m.t = truth.t;
  if (s.encoder_counts > 0.0) {
    const double step = 2.0 * M_PI / s.encoder_counts;
    for (int j = 0; j < 12; ++j) m.q[j] = step * std::round(truth.q[j] / step);
  } else {
    m.q = truth.q;
  }
  for (int i = 0; i < 3; ++i) {
    m.gyro[i] = truth.gyro[i] + s.gyro_bias[i] + normal(s.gyro_noise);
    m.accelerometer[i] = truth.accelerometer[i] + normal(s.accelerometer_noise);
  }
  for (int f = 0; f < 2; ++f)
    for (int i = 0; i < 3; ++i) {
      m.ft[f].force[i] = truth.ft[f].force[i] + normal(s.force_noise);
      m.ft[f].torque[i] = truth.ft[f].torque[i] + normal(s.torque_noise);
    }
}

}  // namespace legmotion
