// Push recovery by stepping (docs/push_recovery.md): from the DCM error, the landing and the
// timing of the swinging step, and the landings of the later steps, sent to the generator through
// change_footstep and change_remaining_swing. Capture-point stepping (Pratt et al. 2006,
// Englsberger et al. 2011) with the step-timing adaptation of Khadiv et al. 2016 reduced to one
// dimension; crossing the legs allowed or forbidden.
//
// Per cycle in the single support of step i (swing side s, stance sole pose P, time to touch-down
// T), with omega = sqrt(g / z_c) and e = xi - xi_ref the DCM error (measured minus the generator's):
//   LIPM with the CoP on its reference:  e(t + T) = e(t) exp(omega T)                        (1)
//   ... with the CoP held at the stance sole's edge, r away from the reference (the room of the
//   stabilizer's DCM feedback, per axis of the stance frame, toward e):
//     e(t + T) - r = (e(t) - r) exp(omega T),  e_r = sign(e) max(0, |e| - r)                  (1')
//   landing:   u = u_nom + e_r exp(omega T)   (u_nom: the landing planned before the push)     (2)
//   later steps j > i:  u_j = u_j,nom + (u - u_nom)                                          (3)
// (2) puts the next CoP under the deviated DCM at touch-down, so the deviation stops growing;
// (3) keeps the gait's shape around the new landing. Bounds, in the stance sole's frame
// (x forward, l = lateral toward the swing foot's own side, 0 at the stance sole's origin):
//   -max_backward <= x <= max_forward,   l_min <= l <= max_outward,
//   l_min = min_lateral (0.15 m) with crossing forbidden, -max_crossing with crossing allowed.
// Timing (4): when u leaves the bounds and timing adaptation is on, T shrinks to the largest
// T' <= T for which u_nom + e exp(omega T') reaches the bounds (the DCM has less time to diverge),
// within what the generator accepts (no change inside the freeze window; at least the new freeze
// window plus min_remaining_swing left, change_timing); u is then clamped into the bounds.
// Crossing (5): a landing on the far side of the stance sole's origin (l < 0) is a crossing step;
// one inside the forbidden region (stance sole (+) the inverted swing sole, grown by the foot
// margin: Sec. IV) is moved fore or aft of it along the stance sole's x axis (toward the side of
// e's forward component, else the nearer), so landing modification A never has to push it back
// across, and the swing planner goes around the stance leg.
// Smoothness: the commanded landing moves at most max_landing_speed dt per cycle. Inside the
// freeze window the generator follows no change: the last landing before it stands.
// A dead band: |e_r exp(omega T)| below `dead_band` leaves the footsteps as planned (the
// stabilizer's CoP control handles it). Allocation-free.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "legmotion/common.hpp"
#include "legmotion/geometry/convex_polygon.hpp"

namespace legmotion {

class PatternGenerator;
enum class ChangeStatus;

struct StepperSettings {
  double gravity = 9.81;     ///< [m/s^2]
  double com_height = 0.0;   ///< z_c [m]; 0: the generator's COG height at construction
  bool allow_crossing = true;
  double min_lateral = 0.15;   ///< [m] l_min with crossing forbidden (the peers' minimum width)
  double max_crossing = 0.20;  ///< [m] how far past the stance sole's origin a crossing may land
  double max_forward = 0.45;   ///< [m]
  double max_backward = 0.35;  ///< [m]
  double max_outward = 0.45;   ///< [m]
  bool adapt_timing = true;
  /// [s] (4) never shortens a step's whole single support below this (Khadiv et al.'s T_min)
  double min_single_support = 0.5;
  /// (4) shortens the time to touch-down by at most retime_rate control periods per cycle
  /// beyond the cycle itself (the plan, and so the reference DCM, changes smoothly)
  double retime_rate = 1.0;
  double dead_band = 0.01;          ///< [m] on |(e - room) exp(omega T)|
  /// [m] the CoP room r of (1'): from the ZMP reference to the stance sole's edge, less this
  /// margin, per axis of the stance frame (never negative)
  double cop_margin = 0.02;
  /// [m/s] the error the stepper uses follows the input at most this fast (a re-timed or moved
  /// plan makes the reference DCM's finite-difference velocity jump for one cycle)
  double max_error_rate = 6.0;
  double max_landing_speed = 1.5;   ///< [m/s] of the commanded landing
  bool shift_later_steps = true;    ///< (3)
  void validate() const;
};

/// What the stepper did in the last cycle.
struct StepperDecision {
  bool active = false;        ///< a step swings and the stepper acts on it
  int step = -1;              ///< the swinging step
  Eigen::Vector2d predicted_error = Eigen::Vector2d::Zero();  ///< e exp(omega T) [m]
  Pose2 landing;              ///< landing sent (world)
  Pose2 nominal;              ///< u_nom (world)
  double remaining = 0.0;     ///< time to touch-down after the decision [s]
  bool crossing = false;      ///< l < 0 (the far side of the stance sole's origin)
  bool clamped = false;       ///< u was clamped into the bounds
  bool retimed = false;       ///< the remaining swing was shortened this cycle
  bool moved_out_of_region = false;  ///< (5) moved fore/aft out of the forbidden region
  int landing_status = 0;     ///< ChangeStatus of the landing change (0 Applied, 1 Frozen, ...)
  bool sent = false;          ///< a landing change was sent this cycle
  int timing_calls = 0;       ///< change_timing calls this cycle (refused ones included)
  bool frozen = false;        ///< the swinging step is in its freeze window: nothing sent
};

class Stepper {
 public:
  /// `generator` must outlive the stepper. Throws InvalidArgument naming a bad setting.
  Stepper(PatternGenerator& generator, const StepperSettings& settings = {});
  /// Call once per cycle before generator.step(), with the DCM error e = xi - xi_ref (world,
  /// horizontal) estimated from the last readings. Allocation-free.
  const StepperDecision& update(const Eigen::Vector2d& dcm_error);
  const StepperDecision& decision() const { return decision_; }
  const StepperSettings& settings() const { return settings_; }
  double omega() const { return omega_; }
  /// Bounds of (2) for a landing of the swing side beside `stance` (world), (x, l) in the stance
  /// frame; clamps p (world) into them and returns whether it moved.
  bool clamp_to_bounds(Side swing_side, const Pose2& stance, Eigen::Vector2d& p) const;
  /// The part of the DCM error `e` (world) beyond the CoP room of the stance sole around
  /// `zmp_ref`, per axis of the stance frame (zero inside the room).
  Eigen::Vector2d beyond_cop_room(Side swing_side, const Pose2& stance, const Eigen::Vector2d& zmp_ref,
                                  const Eigen::Vector2d& e) const;

 private:
  PatternGenerator& gen_;
  StepperSettings settings_;
  double omega_ = 0.0, dt_ = 0.0;
  int step_ = -1;                       // the step whose nominal landings are held
  std::vector<Pose2> nominal_;          // u_nom of every step (capacity: max_footsteps)
  std::size_t known_ = 0;               // steps whose u_nom is recorded
  Pose2 commanded_;                     // the landing last sent for step_
  Eigen::Vector2d error_ = Eigen::Vector2d::Zero();  // the rate-limited DCM error
  ConvexPolygon sole_[2];  // each foot's outline, in its sole frame
  double foot_margin_ = 0.03;
  StepperDecision decision_;
};

}  // namespace legmotion
