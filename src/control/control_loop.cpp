// One control cycle around the pattern generator (control_loop.hpp).
#include "legmotion/control/control_loop.hpp"

#include <chrono>
#include <cmath>

#include "legmotion/pattern_generator.hpp"

namespace legmotion {

namespace {
using Clock = std::chrono::steady_clock;
double us(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::micro>(b - a).count(); }
}  // namespace

void ControlLoopSettings::validate() const {
  base.validate();
  contact.validate();
  command.validate();
}

ControlLoop::ControlLoop(PatternGenerator& generator, const ControlLoopSettings& settings, Controller* controller)
    : gen_(generator),
      settings_(settings),
      controller_(controller ? controller : &pass_through_),
      base_(settings.base),
      contacts_(settings.contact) {
  settings_.validate();
  gen_.enable_corrections(settings_.command);
  for (auto& w : waist_hist_) w = gen_.output().waist.translation();
}

void ControlLoop::calibrate(const Sensors& readings) {
  const Eigen::Matrix3d Rw = gen_.output().waist.linear();
  base_.calibrate(readings.gyro, readings.accelerometer, std::atan2(Rw(1, 0), Rw(0, 0)));
  started_ = true;
  last_t_ = readings.t;
}

const StateEstimate& ControlLoop::estimate(const Sensors& readings) {
  readings_ = readings;
  const CycleOutput& ref = gen_.output();
  // The generator's waist positions: the planned acceleration of the IMU (central difference,
  // one cycle behind the newest sample).
  if (hist_n_ == 0 || ref.t > last_t_ + 1e-12) {
    waist_hist_[2] = waist_hist_[1];
    waist_hist_[1] = waist_hist_[0];
    waist_hist_[0] = ref.waist.translation();
    ++hist_n_;
  }
  const double dt = gen_.settings().control_period;
  const Eigen::Vector3d a = hist_n_ >= 3 ? Eigen::Vector3d((waist_hist_[0] - 2.0 * waist_hist_[1] + waist_hist_[2]) / (dt * dt))
                                         : Eigen::Vector3d::Zero();
  if (!started_) {
    const Eigen::Matrix3d Rw = ref.waist.linear();
    base_.reset_from_accelerometer(readings.accelerometer, std::atan2(Rw(1, 0), Rw(0, 0)));
    started_ = true;
  } else {
    base_.update(readings.gyro, readings.accelerometer, a, readings.t - last_t_ > 0 ? readings.t - last_t_ : dt);
  }
  last_t_ = readings.t;
  contacts_.update(readings.t, readings.ft, ref.sole);
  state_.t = readings.t;
  state_.base_orientation = base_.orientation();
  state_.base_angular_velocity = base_.angular_velocity();
  state_.gyro_bias = base_.gyro_bias();
  state_.base_tilt = base_.tilt();
  state_.contacts = contacts_.estimate();
  return state_;
}

const CommandOutput& ControlLoop::cycle(const Sensors& readings) {
  const auto t0 = Clock::now();
  estimate(readings);
  const auto t1 = Clock::now();
  ControllerInput in;
  in.sensors = &readings_;
  in.estimate = &state_;
  in.reference = &gen_.output();
  in.command = &gen_.command();
  controller_->compute(in, corrections_);
  gen_.set_corrections(corrections_);
  const auto t2 = Clock::now();
  gen_.step();
  const auto t3 = Clock::now();
  times_.estimation = us(t0, t1);
  times_.controller = us(t1, t2);
  times_.generator = us(t2, t3);
  times_.total = us(t0, t3);
  return gen_.command();
}

}  // namespace legmotion
