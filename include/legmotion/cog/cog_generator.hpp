// The COG pattern generator of Fig. 2 (Section II): from the footprints, a COG trajectory and the
// ZMP of its cart-table model, generated together and open to footprint changes at any cycle, and
// the waist reference that the constraint solver tracks instead of the COG.
//
//   p_plan(t)      ZmpReference (the planned ZMP from the footprints)
//   c_k, c'_k, c''_k  PreviewControl on p_plan sampled at k dt .. (k + N) dt
//   zmp_ref_k = c_k - (z_c / g) c''_k,  c_z = z_c
//   waist_k   = c_k + R_z(psi_k) o,      waist'_k = c'_k + psi'_k e_z x R_z(psi_k) o
// where o is the waist offset from the COG in the initial posture (in the initial waist-yaw
// frame; Section II: "a constant vector ... the offset vector between the waist and COG in the
// initial posture") and psi the waist yaw: constant in double support, and in the single support
// of step i a minimum-jerk move to the angular mean of the support yaw and the current landing
// yaw, reached at the landing with zero rate and acceleration. Each cycle evaluates the quintic
// that joins the current (psi, psi', psi'') to that target one period ahead, so a landing change
// re-targets it without a jump in psi, psi' or psi''.
#pragma once

#include <Eigen/Core>

#include "legmotion/cog/preview_control.hpp"
#include "legmotion/cog/zmp_reference.hpp"
#include "legmotion/footstep_plan.hpp"

namespace legmotion {

struct CogState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< COG, world [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  ///< [m/s^2]
  Eigen::Vector2d zmp_ref = Eigen::Vector2d::Zero();   ///< cart-table ZMP of the COG above [m]
  Eigen::Vector2d zmp_plan = Eigen::Vector2d::Zero();  ///< planned ZMP at this time [m]
};

struct WaistReference {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< waist, world [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< [m/s]
  double yaw = 0.0;       ///< [rad], continuous (not wrapped) along the walk
  double yaw_rate = 0.0;  ///< [rad/s]
};

class CogGenerator {
 public:
  /// plan: owned by the caller, who may change landing poses and append footsteps at any cycle
  /// (then call notify_plan_changed()). initial_com: COG at t = 0, at rest; its z must equal
  /// settings.com_height. waist_offset: waist minus COG in the initial posture, in the frame of
  /// initial_waist_yaw [rad]. zmp_points: each foot's ZMP point in its sole frame
  /// (ZmpReference). Throws InvalidArgument naming the bad argument or setting.
  CogGenerator(const FootstepPlan* plan, const CogSettings& settings,
               const Eigen::Vector3d& initial_com, const Eigen::Vector3d& waist_offset,
               double initial_waist_yaw, const ZmpPoints& zmp_points = {});

  /// A copy of `other` (gains, settings, state) that reads `plan` instead of other's plan.
  CogGenerator(const CogGenerator& other, const FootstepPlan* plan);
  /// Takes the state of `other` (built with the same settings and ZMP points), keeping this
  /// generator's own plan: a shadow of `other` on a copy of its plan (the landing look-ahead,
  /// landing/landing_lookahead.hpp). O(N), allocation-free.
  void copy_state(const CogGenerator& other);
  /// Refreshes the whole preview window from the plan (O(N), allocation-free).
  void notify_plan_changed();
  /// Advances one control period (O(N), allocation-free).
  void update();
  /// Reference shift (unused unless called): at the next update() the preview-control state
  /// (c, c') moves toward a measured COM position and velocity (horizontal, world) by the
  /// first-order law  x <- x + (1 - exp(-dt / tau)) (x_measured - x),  c'' kept; called every
  /// cycle with the measured state, the generator's COG converges to it with time constant tau
  /// (>= 0.5 s, throws InvalidArgument("time_constant") otherwise) while the preview controller
  /// goes on planning from the moved state toward the ZMP reference: no jump in the commanded
  /// motion (a move of at most 1 % of the error per 5 ms period at tau = 0.5 s), the augmented
  /// system's increments kept (PreviewControl::shift_state). For controllers that need the plan
  /// to follow a disturbance (docs/pipeline.md, "Reference shift").
  void shift_toward(const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity, double time_constant);

  double time() const { return static_cast<double>(cycle_) * settings_.control_period; }
  long cycle() const { return cycle_; }
  const CogState& state() const { return state_; }
  const WaistReference& waist() const { return waist_; }
  const CogSettings& settings() const { return settings_; }
  const ZmpReference& zmp_reference() const { return zmp_; }
  const PreviewControl& preview_control() const { return preview_; }

 private:
  double sample_time(long cycle) const {
    return static_cast<double>(cycle) * settings_.control_period;
  }
  void update_yaw();
  void refresh_outputs();

  const FootstepPlan* plan_;
  CogSettings settings_;
  ZmpReference zmp_;
  PreviewControl preview_;
  double com_z_;
  Eigen::Vector3d waist_offset_;  ///< in the waist-yaw frame
  long cycle_ = 0;
  bool shift_pending_ = false;
  Eigen::Vector2d shift_com_ = Eigen::Vector2d::Zero(), shift_velocity_ = Eigen::Vector2d::Zero();
  double shift_gain_ = 0.0;
  double yaw_ = 0.0, yaw_rate_ = 0.0, yaw_acc_ = 0.0;
  CogState state_;
  WaistReference waist_;
};

}  // namespace legmotion
