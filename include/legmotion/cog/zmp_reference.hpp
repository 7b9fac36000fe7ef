// The ZMP reference planned from the footprints and their timing (zmp_plan), the input of the
// COG pattern generator of Fig. 2 (Section II).
//
// With s_i the support sole origin of step i (the foot that does not swing, at its pose once the
// steps before i have landed), c_0 the centre of the start stance, c_f the centre of the final
// stance, and sigma(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 (minimum jerk, zero rate and
// acceleration at both ends):
//   initial double support [0, T_0):   c_0 for the first half, then c_0 -> s_0 over the second
//   single support of step i:          s_i
//   double support after step i < n-1: s_i -> s_{i+1}  (s_{i+1} is where step i landed)
//   double support after the last step: s_{n-1} -> c_f
//   final double support, t >= end_time(): c_f
// where a -> b over [t_a, t_b) is a + sigma((t - t_a) / (t_b - t_a)) (b - a).
// Standing still for the first half of the initial double support lets the COG start from rest;
// reaching c_f when the final double support begins leaves all of it for the COG to come to rest
// (the closed loop's slowest pole has a time constant of about 0.3 s with the default settings).
// An empty plan stands at c_0. Every query reads the plan, so a changed landing pose or an appended
// footstep shows at once.
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "legmotion/footstep_plan.hpp"

namespace legmotion {

class ZmpReference {
 public:
  /// `plan` is owned by the caller and must outlive this object (InvalidArgument if null).
  explicit ZmpReference(const FootstepPlan* plan);

  /// Planned ZMP at time t [s] (world, ground plane). Allocation-free, O(log n).
  Eigen::Vector2d at(double t) const;

  /// Centre of the start stance (midpoint of the two start soles).
  Eigen::Vector2d start_center() const;
  /// Centre of the stance after the last footstep.
  Eigen::Vector2d final_center() const;
  /// Support sole origin during step i's single support.
  Eigen::Vector2d support_position(std::size_t i) const;

  /// The transfer profile sigma on [0, 1] (clamped outside).
  static double transfer_profile(double tau);

  const FootstepPlan& plan() const { return *plan_; }

 private:
  const FootstepPlan* plan_;
};

}  // namespace legmotion
