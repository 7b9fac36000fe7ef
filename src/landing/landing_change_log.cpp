#include "legmotion/landing/landing_change_log.hpp"

#include <cmath>

namespace legmotion {

const char* to_string(LandingCause c) {
  switch (c) {
    case LandingCause::Request: return "request";
    case LandingCause::Overlap: return "overlap";
    case LandingCause::Reach: return "reach";
    case LandingCause::Prediction: return "prediction";
    case LandingCause::Landed: return "landed";
  }
  return "unknown";
}

void LandingChangeLog::record(double t, double dt, int step, LandingCause cause, const Pose2& from, const Pose2& to,
                              double touch_down) {
  // The same step and cause changed at the previous cycle: one entry (look back a few entries,
  // the next step's overlap check interleaves with the reach moves of the swinging one).
  const std::size_t n = entries_.size();
  for (std::size_t k = 0; k < 4 && k < n; ++k) {
    LandingChange& e = entries_[n - 1 - k];
    if (e.step == step && e.cause == cause && t - e.t_last <= 1.5 * dt && t >= e.t_last) {
      e.t_last = t;
      e.to = to;
      e.touch_down = touch_down;
      ++e.cycles;
      return;
    }
  }
  if (entries_.size() >= entries_.capacity()) {
    ++dropped_;
    return;
  }
  LandingChange e;
  e.step = step;
  e.cause = cause;
  e.t_first = e.t_last = t;
  e.from = from;
  e.to = to;
  e.touch_down = touch_down;
  entries_.push_back(e);
}

}  // namespace legmotion
