// The ZMP reference planned from the footprints and their timing (zmp_plan), the input of the
// COG pattern generator of Fig. 2 (Section II).
//
// With s_i the ZMP point of the support foot of step i (the foot that does not swing, at its pose
// once the steps before i have landed): its sole pose (x, y, yaw) moved by the foot's ZMP point
// z_side in its sole frame, s_i = (x, y) + R(yaw) z_side (RobotConfig::zmp_point_of: the sole
// polygon's centroid by default, docs/robot-config.md), c_0 the centre of the start stance (the
// midpoint of the two feet's ZMP points), c_f the centre of the final stance, and sigma(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 (minimum jerk, zero rate and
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

/// The ZMP point of each foot in its sole frame, [0] left, [1] right (zero: the sole origin).
struct ZmpPoints {
  Eigen::Vector2d point[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
};

class ZmpReference {
 public:
  /// `plan` is owned by the caller and must outlive this object (InvalidArgument if null).
  /// Footstep poses are sole-frame poses; `points` moves the ZMP onto each foot's ZMP point.
  explicit ZmpReference(const FootstepPlan* plan, const ZmpPoints& points = {});

  /// Planned ZMP at time t [s] (world, ground plane). Allocation-free, O(log n).
  Eigen::Vector2d at(double t) const;

  /// Centre of the start stance (midpoint of the two start soles).
  Eigen::Vector2d start_center() const;
  /// Centre of the stance after the last footstep.
  Eigen::Vector2d final_center() const;
  /// Support foot's ZMP point during step i's single support.
  Eigen::Vector2d support_position(std::size_t i) const;
  /// ZMP point of a foot of side s whose sole frame is at `sole` (world).
  Eigen::Vector2d point_of(const Pose2& sole, Side s) const;
  const ZmpPoints& points() const { return points_; }

  /// The transfer profile sigma on [0, 1] (clamped outside).
  static double transfer_profile(double tau);

  const FootstepPlan& plan() const { return *plan_; }

 private:
  const FootstepPlan* plan_;
  ZmpPoints points_;
};

}  // namespace legmotion
