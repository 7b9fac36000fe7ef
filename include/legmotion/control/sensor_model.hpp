// Simulated sensor imperfections: what a simulator's exact readings become before a controller
// sees them. Noise is white and Gaussian per sample, the gyro bias constant, encoders quantized:
//   gyro  = w + b + n_g,   accelerometer = f + n_a,   force = F + n_F,   torque = T + n_T,
//   q     = 2 pi / N round(q_true N / (2 pi)),  N = encoder_counts
// Defaults are the floors of docs/simulation.md ("Sensors"). Seeded: a run is reproducible.
#pragma once

#include <cstdint>
#include <random>

#include "legmotion/control/sensors.hpp"

namespace legmotion {

struct SensorNoiseSettings {
  double gyro_noise = 0.005;         ///< [rad/s] standard deviation per sample
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Constant(0.002);  ///< [rad/s] constant
  double accelerometer_noise = 0.02; ///< [m/s^2]
  double force_noise = 0.5;          ///< [N]
  double torque_noise = 0.02;        ///< [N m]
  double encoder_counts = 65536.0;   ///< per revolution (2^16); 0: not quantized
  std::uint64_t seed = 1;
  /// Non-negative and finite; throws InvalidArgument naming the field.
  void validate() const;
  /// Every noise, bias and quantization off (exact readings).
  static SensorNoiseSettings none();
};

class SensorModel {
 public:
  explicit SensorModel(const SensorNoiseSettings& settings = {});
  /// The reading of the exact values `truth` (allocation-free).
  void apply(const Sensors& truth, Sensors& measured);
  const SensorNoiseSettings& settings() const { return settings_; }

 private:
  double normal(double sigma);
  SensorNoiseSettings settings_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
};

}  // namespace legmotion
