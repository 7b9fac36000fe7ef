#include "legmotion/solver/stiffness_schedule.hpp"

#include <algorithm>
#include <cmath>

#include "legmotion/common.hpp"

namespace legmotion {

void StiffnessScheduleSettings::validate() const {
  if (!std::isfinite(low) || low <= 0.0) throw InvalidArgument("stiffness_low", "must be finite and > 0");
  if (!std::isfinite(high) || high < low) throw InvalidArgument("stiffness_high", "must be finite and >= stiffness_low");
  if (!std::isfinite(hold_fraction) || hold_fraction < 0.0)
    throw InvalidArgument("stiffness_hold_fraction", "must be finite and >= 0");
  if (!std::isfinite(ramp_fraction) || ramp_fraction <= 0.0)
    throw InvalidArgument("stiffness_ramp_fraction", "must be finite and > 0");
  if (hold_fraction + ramp_fraction > 0.5)
    throw InvalidArgument("stiffness_ramp_fraction", "hold and ramp fractions must add up to at most 0.5");
}

StiffnessSchedule::StiffnessSchedule(const StiffnessScheduleSettings& settings) : settings_(settings) {
  settings_.validate();
  log_ratio_ = std::log(settings_.low / settings_.high);
}

double StiffnessSchedule::weight(double phase) const {
  if (std::isnan(phase)) return settings_.high;
  const double s = std::clamp(phase, 0.0, 1.0);
  const double u = std::min(s, 1.0 - s);
  const double h = settings_.hold_fraction;
  const double r = settings_.ramp_fraction;
  if (u <= h) return settings_.high;
  if (u >= h + r) return settings_.low;
  const double beta = 0.5 * (1.0 - std::cos(M_PI * (u - h) / r));
  return settings_.high * std::exp(beta * log_ratio_);
}

double StiffnessSchedule::log_slope_bound() const { return 0.5 * M_PI * (-log_ratio_) / settings_.ramp_fraction; }

}  // namespace legmotion
