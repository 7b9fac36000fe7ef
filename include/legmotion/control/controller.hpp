// The pluggable stage between the pattern generator and the servos: sensors and the generator's
// reference in, corrections out (docs/simulation.md). A controller sees only what a robot has:
// the readings of the previous cycle, the state estimated from them, the generator's output.
#pragma once

#include "legmotion/control/base_estimator.hpp"
#include "legmotion/control/contact_estimator.hpp"
#include "legmotion/control/corrected_command.hpp"
#include "legmotion/control/sensors.hpp"

namespace legmotion {

struct CycleOutput;

/// The state estimated from one cycle's readings.
struct StateEstimate {
  double t = 0.0;                                                  ///< time of the readings [s]
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();  ///< waist IMU to world
  Eigen::Vector3d base_angular_velocity = Eigen::Vector3d::Zero();  ///< IMU frame, bias removed [rad/s]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();              ///< [rad/s]
  double base_tilt = 0.0;                                           ///< [rad]
  ContactEstimate contacts;
};

struct ControllerInput {
  const Sensors* sensors = nullptr;      ///< the readings (one cycle late)
  const StateEstimate* estimate = nullptr;
  const CycleOutput* reference = nullptr;  ///< the generator's last output (its own state)
  const CommandOutput* command = nullptr;  ///< the last command sent to the servos
};

class Controller {
 public:
  virtual ~Controller() = default;
  /// Writes this cycle's corrections; must not allocate.
  virtual void compute(const ControllerInput& in, GeneratorCorrections& out) = 0;
  virtual const char* name() const = 0;
};

/// No corrections: the servos get the generator's output (open loop through the same path).
class PassThroughController final : public Controller {
 public:
  void compute(const ControllerInput&, GeneratorCorrections& out) override { out = GeneratorCorrections{}; }
  const char* name() const override { return "pass_through"; }
};

}  // namespace legmotion
