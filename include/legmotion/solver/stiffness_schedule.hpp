// Stiffness of the relaxed swing-foot constraints, W_e of Eq. (7)-(9), over the single-support
// phase s in [0, 1] (Section III-C): stiff (1e5) at the beginning and the end so that the swing
// foot leaves and lands where the reference says, soft (1e3) in the middle so that it can yield
// to the collision dampers (the paper's values, Section III-D).
//
// Profile: a raised cosine in log space between two plateaus, symmetric about s = 1/2. With
// u = min(s, 1 - s), h = hold_fraction, r = ramp_fraction,
//   beta(u) = 0                                     for u <= h
//           = (1 - cos(pi (u - h) / r)) / 2          for h < u < h + r
//           = 1                                     for u >= h + r
//   W_e(s)  = high * (low / high)^beta(u)
// log W_e is C1 in s (beta' vanishes at both ends of each ramp) and
//   |d ln W_e / ds| <= (pi / 2) ln(high / low) / r.
// Log space because the weight spans two decades: a linear blend would stay near `high` for most
// of the ramp and then drop abruptly.
#pragma once

namespace legmotion {

struct StiffnessScheduleSettings {
  double high = 1e5;            ///< W_e at the beginning and the end of single support
  double low = 1e3;             ///< W_e in the middle
  double hold_fraction = 0.1;   ///< h: plateau at `high` at each end, fraction of the phase
  double ramp_fraction = 0.25;  ///< r: length of each ramp; the `low` plateau lasts 1 - 2 (h + r)
  /// Throws InvalidArgument naming the field.
  void validate() const;
};

class StiffnessSchedule {
 public:
  explicit StiffnessSchedule(const StiffnessScheduleSettings& settings = {});
  /// W_e at single-support phase s; s is clamped to [0, 1], a NaN phase gives `high` (stiff).
  double weight(double phase) const;
  /// The bound on |d ln W_e / ds| stated above.
  double log_slope_bound() const;
  const StiffnessScheduleSettings& settings() const { return settings_; }

 private:
  StiffnessScheduleSettings settings_;
  double log_ratio_ = 0.0;  ///< ln(low / high) <= 0
};

}  // namespace legmotion
