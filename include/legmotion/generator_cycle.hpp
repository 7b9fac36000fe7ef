// One control cycle of Fig. 2 on a generator state: support switch and swing start (Sec. IV),
// COG generator (Sec. II), swing-leg generator (Alg. 1-2), constraint solver (Eq. 7-9), landing
// modification B (Eq. 10-11) then A (Sec. V-A), kinematics of the new state and touch-down.
//
// PatternGenerator runs it on its own state; the landing look-ahead (landing_lookahead.hpp) runs
// the very same function on a preallocated shadow copy of that state, so a prediction is made by
// the generator's own stages, not by a model of them (docs/pipeline.md, issue 13).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "legmotion/cog/cog_generator.hpp"
#include "legmotion/common.hpp"
#include "legmotion/footstep_plan.hpp"
#include "legmotion/geometry/convex_polygon.hpp"
#include "legmotion/model/leg_kinematics.hpp"
#include "legmotion/solver/leg_qp.hpp"
#include "legmotion/swing/swing_trajectory.hpp"

namespace legmotion {

class RobotModel;
class CorrectedCommand;
struct GeneratorSettings;
struct RealizedFootstep;
class LandingChangeLog;

/// What every cycle reads and never changes: the robot, the soles, the settings.
struct CycleContext {
  const RobotModel* model = nullptr;
  const ConvexPolygon* sole = nullptr;  ///< [2]: each foot's outline in its sole frame
  const GeneratorSettings* settings = nullptr;
  double dt = 0.005;
};

/// Everything a cycle carries to the next one. assign() copies one state into another without
/// allocating once reserve() was called with enough room (the shadow of the look-ahead).
struct CycleState {
  FootstepPlan plan;
  SwingTrajectory swing;
  std::unique_ptr<CogGenerator> cog;  ///< reads `plan` of this state
  LegKinematics kin;                  ///< at q, in the support frame (reused by the next cycle)
  LegQpInput qp_in;
  Vector12 q = Vector12::Zero();
  long cycle = 0;
  Side support = Side::Left;                                        ///< frame of the QP (and of kin)
  Eigen::Isometry3d support_world = Eigen::Isometry3d::Identity();  ///< fixed while that sole stands
  Eigen::Isometry3d held_other = Eigen::Isometry3d::Identity();     ///< the other sole in S, while it stands
  /// The swing sole's commanded horizontal velocity of the last single-support cycle, in S
  /// (J_xy qdot), for the velocity-step limit (GeneratorSettings::swing_velocity_step).
  Eigen::Vector2d swing_velocity = Eigen::Vector2d::Zero();
  bool swing_velocity_valid = false;
  int swinging = -1;  ///< step being swung, -1 none
  int landed = 0;     ///< steps completed
  bool failed = false;
  bool done = false;

  CycleState(const ConvexPolygon& left_sole, const ConvexPolygon& right_sole, const SwingSettings& ss)
      : swing(left_sole, right_sole, ss) {}
  double time(double dt) const { return static_cast<double>(cycle) * dt; }
  /// Copies `o` into this state (its COG generator must exist and keeps reading this plan).
  void assign(const CycleState& o);
};

/// The main generator's side effects of a cycle; the shadow passes none.
struct CycleHooks {
  std::vector<RealizedFootstep>* footprints = nullptr;
  std::string* failure = nullptr;
  CorrectedCommand* command = nullptr;
  LandingChangeLog* log = nullptr;
  bool footprints_changed = false;  ///< set by the cycle
};

/// What one cycle did (outputs and stage times).
struct CycleTrace {
  using Clock = std::chrono::steady_clock;
  const LegQpResult* result = nullptr;
  bool velocity_limited = false;       ///< the swing row's reference was rate-limited (a second solve)
  bool single = false;
  bool swing_started = false;          ///< a swing started this cycle (a landing is set: Sec. IV)
  bool stopped = false;                ///< the cycle did not run (finished, failed or a missed landing)
  int touched_down = -1;               ///< the step whose sole touched down at the end of this cycle
  Pose2 commanded_landing;             ///< the plan's landing of that step at touch-down (before the
                                       ///< landed pose replaced it): what landing modification ended with
  Eigen::Vector3d waist_target = Eigen::Vector3d::Zero();
  Eigen::Vector3d swing_reference = Eigen::Vector3d::Zero();  ///< world, swing sole origin
  double waist_yaw = 0.0;
  Clock::time_point t[7];  ///< start, swing start done, COG, references, QP, command, landing modification
};

/// Landing modification A (Sec. V-A) of step i against the foot it is placed beside (where step
/// i-1 lands, or the start stance). Returns true when it moved the landing.
bool refresh_overlap(const CycleContext& ctx, FootstepPlan& plan, std::size_t i, CycleHooks* hooks);

/// One control cycle of Fig. 2 on `s` (docs/pipeline.md). Never allocates when hooks is null
/// (the failure text of the main generator is the only allocation, once, when a walk fails).
void run_cycle(const CycleContext& ctx, CycleState& s, LegQp& qp, CycleHooks* hooks, CycleTrace& trace);

/// The support sole becomes s: its world pose from the kinematics (it stands still).
void switch_support(const CycleContext& ctx, CycleState& st, Side s);

}  // namespace legmotion
