// Swing-leg reference generator of Section IV (Algorithm 1 with Algorithm 2).
//
// Horizontal (x, y): every cycle the shortest path from the target to the current landing
// position around the forbidden region is recomputed and chosen by the outside half-line
// (swing_path.hpp); the target advances along it by the fraction dt / (t_remain - t_offset) of
// its length, so it moves at constant speed and reaches the landing t_offset before touch-down;
// the reference pursues it by the minimum-jerk law (Algorithm 2, hoff_arbib.hpp) with horizon
// t_offset, then, once t_remain <= t_offset, pursues the landing itself with horizon t_remain:
//   t_remain > t_offset:  target <- Divide(path, dt / (t_remain - t_offset)); HoffArbib(t_offset)
//   otherwise:            target <- landing;                                HoffArbib(t_remain)
// Vertical: z = 64 h s^3 (1 - s)^3 with s the single-support phase (zero velocity and
// acceleration at lift-off and touch-down, peak h at s = 1/2); a re-timing (set_duration) warps
// s(t) by a quintic to the new touch-down.
// Yaw: minimum-jerk (Algorithm 2, horizon t_remain) from the lift-off yaw to the landing yaw,
// re-targeted when the landing changes; the goal is the landing yaw + 2 pi k nearest the
// current yaw (k = 0 unless the turn exceeds pi).
// At the last period the reference is exactly the landing pose with zero velocity.
#pragma once

#include <Eigen/Core>

#include "legmotion/common.hpp"
#include "legmotion/geometry/convex_polygon.hpp"
#include "legmotion/swing/hoff_arbib.hpp"
#include "legmotion/swing/swing_path.hpp"

namespace legmotion {

enum class SwingPlanner {
  Minkowski,  ///< shortest path around the forbidden region (Section IV)
  Straight    ///< straight segment to the landing (the conventional generator)
};

struct SwingSettings {
  double control_period = 0.005;  ///< dt [s]
  /// t_offset = t_offset_ratio * single support: the delay with which the reference pursues the
  /// target (0.7 s single support: 0.14 s, 28 periods). Larger: smoother but larger corner
  /// cutting into the forbidden region; smaller: larger accelerations.
  double t_offset_ratio = 0.2;
  /// Landing changes are refused once t_remain <= freeze_window_ratio * single support; must be
  /// >= t_offset_ratio so the final approach (horizon t_remain -> dt) never sees a new goal.
  double freeze_window_ratio = 0.25;
  double foot_margin = 0.03;  ///< gap kept between the soles [m] (Section V-C: 3 cm)
  /// How the target of Algorithm 1 progresses along the path. false: constant speed, as
  /// printed. true: the same path and end time with minimum-jerk timing of the progress, so the
  /// swing leg starts and stops gently; its reaction moves the multi-body ZMP less
  /// (docs/swing.md, docs/experiments.md).
  bool smooth_target = false;
  SwingPlanner planner = SwingPlanner::Minkowski;

  /// Throws InvalidArgument naming the field.
  void validate() const;
};

/// Reference of the swing sole origin, world frame.
struct SwingReference {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double yaw_rate = 0.0;
  double yaw_acc = 0.0;
};

class SwingTrajectory {
 public:
  /// `sole_polygon` is the sole outline in the sole frame (both feet share it). Validates the
  /// settings.
  SwingTrajectory(const ConvexPolygon& sole_polygon, const SwingSettings& settings = {});
  /// Each foot with its own outline (RobotConfig::sole_polygon_of), each in its own sole frame.
  SwingTrajectory(const ConvexPolygon& left_sole, const ConvexPolygon& right_sole,
                  const SwingSettings& settings = {});

  /// Starts a swing: the swing sole lifts off from `start` (its current world pose, on the
  /// ground), around the support sole `support` (world), toward `landing`, lasting `duration` [s]
  /// (rounded to whole control periods, at least one), lifting to `step_height`. Throws
  /// InvalidArgument("duration" / "step_height", ...) when invalid.
  void start(Side swing_side, const Pose2& support, const Pose2& start, const Pose2& landing,
             double duration, double step_height);

  /// Changes the landing pose mid-swing. Returns false (and changes nothing) inside the freeze
  /// window or when no swing is running.
  bool set_landing(const Pose2& landing);
  /// Landing correction by the relaxation feedback of Eq. (10)-(11): small moves made every
  /// cycle toward where the foot can reach, so they are followed inside the freeze window too.
  /// Returns false (and changes nothing) for a non-finite pose or an inactive swing.
  bool correct_landing(const Pose2& landing);
  /// True inside the freeze window, after touch-down and before the first start().
  bool frozen() const;

  /// Re-times the running swing: its whole single support becomes `duration` [s] (rounded to
  /// whole periods), so touch-down moves to start + duration; t_offset and the freeze window are
  /// recomputed from the new duration. Refused (false, nothing changed) when no swing runs, inside
  /// the freeze window, or when the new time to touch-down would not exceed the new freeze window
  /// by at least `min_remaining` [s] (the final approach keeps its full length). Horizontal and yaw
  /// pursuits carry on from their state with the new time to go (Algorithm 1-2 are re-planned
  /// every cycle, so they stay continuous); the vertical keeps its profile z = f(s) and only the
  /// phase s is re-timed: s(t) becomes the quintic from its current (s, s', s'') to s = 1 at the
  /// new touch-down with the mean rate (1 - s) / t_remain and s'' = 0, so z, z' and z'' stay
  /// continuous at the change and touch-down keeps zero velocity and acceleration (f'(1) = f''(1)
  /// = 0). Without a re-timing s = elapsed / duration, as before.
  bool set_duration(double duration, double min_remaining = 0.0);
  /// True once set_duration re-timed the running swing.
  bool retimed() const { return retimed_; }

  /// Advances one control period and returns the reference at the new time. At the last period
  /// of the swing the reference equals the landing pose exactly (on the ground, zero velocity);
  /// afterwards it stays there.
  const SwingReference& update();

  /// Time to touch-down [s].
  double remaining() const;
  /// Elapsed fraction of the single support, in [0, 1] (after a re-timing: the warped phase s).
  double phase() const;
  bool active() const { return active_; }
  bool finished() const { return active_ && done_ >= total_; }

  const SwingReference& reference() const { return reference_; }
  const SwingSettings& settings() const { return settings_; }
  const ConvexPolygon& sole_polygon() const { return soles_[0]; }
  const ConvexPolygon& sole_polygon(Side s) const { return soles_[index(s)]; }
  Side swing_side() const { return swing_side_; }
  const Pose2& support() const { return support_; }
  const Pose2& landing() const { return landing_; }
  double duration() const { return total_ * settings_.control_period; }
  double t_offset() const { return offset_ * settings_.control_period; }
  double freeze_window() const { return freeze_ * settings_.control_period; }

  // Inspection (figures, tests).
  /// Forbidden region of the swing sole origin (support grown by the margin, swing sole at the
  /// landing yaw).
  const ConvexPolygon& forbidden_region() const { return region_; }
  const Eigen::Vector2d& half_line_origin() const { return half_line_origin_; }
  const Eigen::Vector2d& half_line_direction() const { return half_line_direction_; }
  /// Candidate paths from the target to the landing (0: counter-clockwise, 1: clockwise around
  /// the region), as last computed (start, set_landing, update).
  const SwingPath& candidate_path(int i) const { return paths_[i & 1]; }
  const SwingPath& chosen_path() const { return paths_[chosen_]; }
  int chosen_index() const { return chosen_; }
  /// The point pursued by the last update (horizontal).
  const Eigen::Vector2d& target() const { return target_; }
  /// Horizon T of the last horizontal Hoff-Arbib step (t_offset or t_remain).
  double horizon() const { return horizon_; }

 private:
  void plan_paths();

  ConvexPolygon soles_[2];  // [0] left, [1] right
  SwingSettings settings_;
  Side swing_side_ = Side::Right;
  Pose2 support_;
  Pose2 landing_;
  double step_height_ = 0.0;
  int total_ = 0;    // periods of the swing
  int done_ = 0;     // periods elapsed
  int offset_ = 1;   // t_offset in periods
  int freeze_ = 1;   // freeze window in periods
  bool active_ = false;
  bool retimed_ = false;  // set_duration changed total_: s(t) is the quintic warp_
  int warp_start_ = 0;    // period at which warp_ starts
  double warp_[6] = {0, 0, 0, 0, 0, 0};  // s(t) = sum warp_[k] t^k, t from warp_start_
  void phase_rates(double& s, double& ds, double& dds) const;  // s, s', s'' at done_

  HoffArbibState x_, y_, yaw_;
  double yaw_goal_ = 0.0;
  Eigen::Vector2d target_ = Eigen::Vector2d::Zero();
  double horizon_ = 0.0;

  ConvexPolygon region_;
  Eigen::Vector2d half_line_origin_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_line_direction_ = Eigen::Vector2d::UnitY();
  SwingPath paths_[2];
  int chosen_ = 0;
  SwingReference reference_;
};

}  // namespace legmotion
