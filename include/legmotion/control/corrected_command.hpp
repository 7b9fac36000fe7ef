// The corrected command: the pattern generator's tasks with a controller's corrections, solved by
// a second leg QP on its own joint state (docs/simulation.md, "Correction interface").
//
// The generator's own state q stays the reference (the QP of Eq. 7-9 integrates it, landing
// modification B reads its relaxation e). The command q_c is integrated by the same QP, with the
// same joint and collision dampers evaluated at q_c, on the corrected tasks, every task expressed
// in the tilted support frame S_c = S R_t:
//   waist:       R_t^T (p_waist + R_S^T d_waist),   R_t^T R_waist        (d_waist: world offset)
//   other sole:  R_t^T (p_other + d_other),         R_t^T R_other R_o   (held in double support,
//                                                                         or swinging in single support)
// with R_t = R_x(tilt_roll) R_y(tilt_pitch) about the support sole origin. The velocities rotate
// the same way and get the corrections' own rates as feed-forward. Corrections are rate limited
// (max_offset_rate, max_tilt_rate), so a step request becomes a ramp and the command has no jump;
// with zero corrections and q_c = q the command equals the reference exactly.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "legmotion/common.hpp"
#include "legmotion/model/leg_kinematics.hpp"
#include "legmotion/solver/leg_qp.hpp"

namespace legmotion {

class RobotModel;

/// Per-cycle corrections of the commanded motion (a stabilizer's output).
struct GeneratorCorrections {
  Eigen::Vector3d waist_offset = Eigen::Vector3d::Zero();       ///< [m] world axes, added to the waist (COM) target
  Eigen::Vector2d support_tilt = Eigen::Vector2d::Zero();       ///< [rad] roll, pitch of the support sole frame S
  /// [m] S axes: the other sole, held in double support or swinging in single support (a
  /// controller returns it to zero in the air; a stabilizer uses it for landing admittance)
  Eigen::Vector3d other_sole_offset = Eigen::Vector3d::Zero();
  Eigen::Vector2d other_sole_tilt = Eigen::Vector2d::Zero();    ///< [rad] roll, pitch of that sole
  /// Finite; |offsets| <= 0.1 m, |tilts| <= 0.2 rad. Throws InvalidArgument naming the field.
  void validate() const;
};

struct CommandSettings {
  double max_offset_rate = 0.2;  ///< [m/s] applied offsets move at most this fast (1 mm per 5 ms)
  double max_tilt_rate = 1.0;    ///< [rad/s] applied tilts (5 mrad per 5 ms)
  void validate() const;
};

/// The command of one cycle. World poses are anchored at the generator's support sole S (the
/// commanded support sole is S R_t).
struct CommandOutput {
  bool active = false;  ///< false: no corrections were ever set, the command is the reference
  Vector12 q = Vector12::Zero();
  Vector12 qdot = Vector12::Zero();
  Eigen::Isometry3d waist = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d sole[2] = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  GeneratorCorrections applied;  ///< the corrections after the rate limits
  double min_distance = 0.0;     ///< smallest sphere-pair surface distance at q [m]
  QpStatus qp_status = QpStatus::Ok;
  double time_us = 0.0;
};

class CorrectedCommand {
 public:
  /// `model` must outlive this object. Starts at q (the generator's state when enabled).
  CorrectedCommand(const RobotModel& model, const LegQpSettings& qp, const CommandSettings& settings,
                   const Vector12& q, Side support, const Eigen::Isometry3d& support_world);
  ~CorrectedCommand();
  CorrectedCommand(const CorrectedCommand&) = delete;
  CorrectedCommand& operator=(const CorrectedCommand&) = delete;

  void set_corrections(const GeneratorCorrections& c) { requested_ = c; }
  const GeneratorCorrections& requested() const { return requested_; }
  /// One cycle, given the tasks the reference QP tracked this cycle (in S) and the frame S.
  /// Allocation-free. (`double_support` is kept for the callers; every correction applies in
  /// both phases.)
  const CommandOutput& update(const LegQpInput& reference, Side support, const Eigen::Isometry3d& support_world,
                              bool double_support);
  const CommandOutput& output() const { return out_; }

 private:
  const RobotModel& model_;
  LegQp qp_;
  CommandSettings settings_;
  double dt_;
  LegKinematics kin_;
  Side kin_support_;
  LegQpInput in_;
  GeneratorCorrections requested_, applied_;
  CommandOutput out_;
};

}  // namespace legmotion
