// Every change of a commanded landing, when and why: the data of the landing-correction figure
// (figures/landing_corrections.png: time of the change against the step's touch-down, issue 13).
// Moves of the same step for the same cause in consecutive cycles (landing modification B moves
// a landing a little every cycle of the final approach) are one entry. Preallocated: record()
// never allocates; when full, later changes are counted in dropped().
#pragma once

#include <cstddef>
#include <vector>

#include "legmotion/common.hpp"

namespace legmotion {

enum class LandingCause {
  Request,     ///< add_footstep / change_footstep (after landing modification A)
  Overlap,     ///< landing modification A on its own (Sec. V-A: the support foot moved)
  Reach,       ///< landing modification B, Eq. (10)-(11), in the final approach of the swing
  Prediction,  ///< adopted from the landing look-ahead (landing_lookahead.hpp)
  Landed,      ///< the sole stands within landing_tolerance of the landing: the footprint follows it
};
/// "request", "overlap", "reach", "prediction", "landed".
const char* to_string(LandingCause c);

struct LandingChange {
  int step = 0;
  LandingCause cause = LandingCause::Request;
  double t_first = 0.0;   ///< time of the first change [s] (the cycle's end time)
  double t_last = 0.0;    ///< time of the last change merged into this entry [s]
  int cycles = 1;         ///< cycles merged
  Pose2 from;             ///< landing before the first change
  Pose2 to;               ///< landing after the last change
  double touch_down = 0;  ///< the step's landing time [s]
};

class LandingChangeLog {
 public:
  void reserve(std::size_t n) { entries_.reserve(n); }
  /// Records a change of step's landing at time t (merged with the entry of the same step and
  /// cause if that one's last change was at the previous cycle, t - dt).
  void record(double t, double dt, int step, LandingCause cause, const Pose2& from, const Pose2& to,
              double touch_down);
  const std::vector<LandingChange>& entries() const { return entries_; }
  long dropped() const { return dropped_; }

 private:
  std::vector<LandingChange> entries_;
  long dropped_ = 0;
};

}  // namespace legmotion
