// The walking pattern generator of Fig. 2, one control cycle at a time:
//
//   footsteps --(landing modification A, Sec. V-A)--> COG generator (waist reference, Sec. II)
//                                                  \-> swing-leg generator (Sec. IV, Alg. 1-2)
//   references --> constraint solver (QP of Eq. 7-9) --> joint velocities --> joint angles
//   relaxation error e --(landing modification B, Eq. 10-11)--> next landing position
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "legmotion/common.hpp"
#include "legmotion/control/corrected_command.hpp"
#include "legmotion/footstep_plan.hpp"
#include "legmotion/landing/landing_change_log.hpp"
#include "legmotion/landing/landing_lookahead.hpp"
#include "legmotion/model/robot_config.hpp"
#include "legmotion/solver/leg_qp.hpp"
#include "legmotion/swing/swing_trajectory.hpp"
#include "legmotion/verdict/check_limits.hpp"

namespace legmotion {

class RobotModel;
class RobotModels;
class WalkChecks;

struct GeneratorSettings {
  double control_period = 0.005;     ///< [s]
  bool collision_avoidance = true;   ///< velocity dampers between collision spheres, Eq. (2)-(3)
  bool joint_limits = true;          ///< velocity dampers on joint angles/velocities, Eq. (4)-(6)
  bool minkowski_planner = true;     ///< Sec. IV planner; false: straight lines (conventional)
  bool landing_modification = true;  ///< Sec. V-A overlap removal and V-B reachability feedback
  bool soft_waist_height = false;    ///< relax the waist height with weight 1.0, Eq. (12)
  double safety_distance = 0.03;     ///< d_s [m]
  double interaction_distance = 0.2; ///< d_i [m]
  double damping = 1.5;              ///< xi [m/s]
  double foot_margin = 0.03;         ///< [m] kept between soles
  /// A swing sole that ends farther than this from its landing pose fails the walk [m].
  double landing_tolerance = 0.005;
  /// Swing pursuit delay t_offset and landing-change freeze window, as fractions of single
  /// support (Algorithm 1; SwingSettings). A longer delay lowers the lift-off acceleration of the
  /// swing leg, whose reaction moves the multi-body ZMP away from the cart-table one.
  /// The waist target is the COG generator's COG plus the constant offset of the initial posture
  /// (Section II), plus com_feedback times the horizontal error of the whole-body COM (from the
  /// kinematics, legs included). 0 is the paper's constant offset; 0.5 halves the part of the
  /// multi-body ZMP error that the swing leg's mass causes (docs/pipeline.md).
  double com_feedback = 0.5;
  double swing_offset_ratio = 0.2;
  /// Waist-yaw relaxation (Sec. VII, LegQpSettings): when both feet are fixed the 12 task rows
  /// leave no freedom, and a turn that puts the hip yaws at their limits has no solution; relaxing
  /// the waist's rotation about the vertical lets the waist lag its yaw reference there, and
  /// return to it once free (docs/solver.md). WhenInfeasible (measured: the 110-degree turns
  /// without any fallback cycle, every other shipped walk unchanged).
  WaistYawRelaxation waist_yaw_relaxation = WaistYawRelaxation::WhenInfeasible;
  double waist_yaw_weight = 1e5;
  double freeze_window_ratio = 0.25;
  /// change_timing() of the swinging step leaves at least the (new) freeze window plus this
  /// much of the swing [s] (docs/pipeline.md, "Step timing during a walk").
  double min_remaining_swing = 0.05;
  /// Eq. (10)-(11) move the landing by the part of |e| above this dead band [m/s]: the optimum
  /// of Eq. (7) trades a small e against joint speed even when the landing is reachable, and
  /// that part must not creep into the footprints (docs/pipeline.md).
  double reach_deadband = 0.05;
  /// ... and at most this fast [m/s] (2 m/s: 1 cm per 5 ms cycle, up to 32 cm over the final
  /// approach of a 0.8 s swing).
  double reach_speed_limit = 2.0;
  /// [m/s] largest change of the swing sole's commanded horizontal velocity in one cycle where
  /// no constraint forces more (issue 13 item 3f: the hand-back of a collision damper or reach
  /// limit to the relaxed rows); 0 disables. Exceeded, the cycle's x, y rows are solved again
  /// with the required velocity limited (generator_cycle.cpp); the dampers stay hard constraints.
  double swing_velocity_step = 0.08;
  /// Predictive landing correction (issue 13, docs/pipeline.md "Landing prediction"): whenever a
  /// landing is set or changed, run the generator's own stages ahead on a shadow state to the
  /// touch-down of the swinging (or next) step and of the one after it, and adopt the landings
  /// that landing modification B would end with (modified_by: reach), so that the COG generator
  /// knows them a swing ahead instead of a few cycles before touch-down (the paper's Fig. 17).
  /// false: the paper's behaviour (B alone, in the final approach). Needs landing_modification.
  bool landing_prediction = true;
  /// Shadow cycles run per control cycle at most (each costs about one cycle of the generator);
  /// a look-ahead longer than this is spread over the following cycles.
  int lookahead_cycles_per_step = 120;
  /// Shadow runs of the fixed-point iteration at most (1 to 3).
  int lookahead_max_runs = 3;
  /// Steps predicted: 1 the swinging (or next) step, 2 also the one after it.
  int lookahead_steps = 2;
  /// Adopt only the part of a predicted move along the lateral axis of the sole the step lands
  /// beside (docs/pipeline.md: the forward part of what B ends with is the swing's detour around
  /// the support foot, and adopted a swing ahead it lengthens the step beyond the rear leg's
  /// reach). false: the whole move.
  bool lookahead_lateral_only = true;
  /// false: a job adopts only when its first run (late correction alone, from the current state)
  /// takes the shadow's cart-table ZMP farther than lookahead_zmp_trigger outside the support
  /// polygon; otherwise nothing is adopted and the walk is the paper's (issue 13 item 3b: where
  /// late correction works, prediction leaves the landings alone). true: always adopt.
  bool lookahead_adopt_always = false;
  /// [m] in [-0.1, 0.1]; negative: trigger that far inside the support polygon already.
  double lookahead_zmp_trigger = 0.0;
  /// A predicted landing closer than this to the commanded one is not adopted, and a run whose
  /// residual is below it ends the iteration [m].
  double lookahead_tolerance = 1e-3;
  /// Run the in-process verdict (verdict/walk_checks.hpp) at the end of every cycle; false times
  /// the core alone (PatternGenerator::checks() is then unavailable).
  bool checks = true;
  /// Its thresholds (d_s is safety_distance above).
  CheckLimits check_limits;
  void validate() const;
  /// The settings of the stages derived from these (the task gain K = 0.5 / control_period).
  LegQpSettings qp_settings() const;
  SwingSettings swing_settings() const;
};

/// Result of a footstep change request.
enum class ChangeStatus {
  Applied,        ///< followed (possibly moved by landing modification A)
  Frozen,         ///< the step is in the final window of its swing: reported, not followed
  AlreadyLanded,  ///< the step's swing has ended
  TooShort,       ///< a re-timing that would leave the swing less than its final approach
};
const char* to_string(ChangeStatus s);

/// A footstep as given and as realized (reported to the footstep planner, Sec. VII).
struct RealizedFootstep {
  int step = 0;
  Side side = Side::Right;
  Pose2 given;        ///< last request that was followed
  Pose2 realized;     ///< landing pose finally commanded (equals the actual landing)
  bool by_overlap = false;  ///< moved by the minimum translation, Sec. V-A
  bool by_reach = false;    ///< moved by the relaxation feedback, Eq. (10)-(11)
  bool by_prediction = false;  ///< ... as predicted by the landing look-ahead (implies by_reach)
  bool landed = false;
  double landing_time = 0.0;  ///< touch-down time [s] as planned now (change_timing moves it)
};

/// Time spent in each stage of one cycle [us].
struct StageTimes {
  double cog = 0, swing = 0, kinematics = 0, qp = 0, landing = 0;
  double checks = 0;  ///< the in-process verdict (WalkChecks::add), 0 when disabled
  double lookahead = 0;  ///< the landing look-ahead's shadow cycles and adoption (0 when none ran)
  double total = 0;   ///< the whole step(), checks included (the corrected command's update excluded)
};

/// Everything one cycle produces. Poses are world poses.
struct CycleOutput {
  double t = 0.0;                 ///< time of this sample [s]
  PhaseInfo phase;
  /// In single support (phase.single()): the foot that stays down at time t, the other side of
  /// the swinging footstep, from the first row of the single support (whose time is its start)
  /// to the last before touch-down. In double support: the sole that is the QP's frame (the
  /// support of the single support before; the left sole before the first step); both stand.
  Side support = Side::Left;
  bool double_support = true;
  Eigen::Matrix<double, 12, 1> q = Eigen::Matrix<double, 12, 1>::Zero();
  Eigen::Matrix<double, 12, 1> qdot = Eigen::Matrix<double, 12, 1>::Zero();
  Eigen::Isometry3d waist = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d sole[2] = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  Eigen::Vector3d cog = Eigen::Vector3d::Zero();
  Eigen::Vector2d zmp_ref = Eigen::Vector2d::Zero();
  Eigen::Vector2d zmp_plan = Eigen::Vector2d::Zero();
  Eigen::Vector3d waist_reference = Eigen::Vector3d::Zero();  ///< the waist target the QP tracked (world)
  Eigen::Vector3d swing_reference = Eigen::Vector3d::Zero();  ///< world, swing sole origin
  Eigen::Vector3d relaxation = Eigen::Vector3d::Zero();       ///< e of Eq. (9)/(12)
  double waist_yaw_reference = 0.0;  ///< the waist yaw the QP tracked (world, continuous) [rad]
  double waist_yaw_relaxation = 0.0; ///< e_psi, the waist-yaw relaxation [rad/s] (0 when hard)
  int qp_fallback_stage = 0;         ///< LegQpResult::fallback_stage
  double swing_yaw_relaxation = 0.0; ///< e_yaw of the swing sole [rad/s] (0 when hard)
  double min_distance = 0.0;      ///< smallest sphere-pair surface distance [m]
  QpStatus qp_status = QpStatus::Ok;
  bool footprints_changed = false;
  LookaheadInfo lookahead;  ///< what the landing look-ahead did in this cycle
  StageTimes time_us;
};

class PatternGenerator {
 public:
  /// Durations (these and every footstep's) are rounded to whole control periods
  /// (footstep_plan.hpp; requested vs used: plan().timing(i)). Throws InvalidArgument("start", ...)
  /// when the robot cannot stand on the stance or its legs are closer than safety_distance there.
  PatternGenerator(const RobotConfig& robot, const GeneratorSettings& settings,
                   const Pose2& start_left, const Pose2& start_right,
                   double initial_double_support = 1.0, double final_double_support = 1.0,
                   std::size_t max_footsteps = 4096);
  /// The same, on models built beforehand (model/robot_models.hpp: once per worker of a sweep,
  /// not a URDF parse per walk) and shared with other generators, which must then run in one
  /// thread at a time. The walk is the same as from models->config() (docs/sweeps.md). Throws
  /// InvalidArgument("models", ...) when null, or without the whole-body model while
  /// settings.checks.
  PatternGenerator(std::shared_ptr<const RobotModels> models, const GeneratorSettings& settings,
                   const Pose2& start_left, const Pose2& start_right,
                   double initial_double_support = 1.0, double final_double_support = 1.0,
                   std::size_t max_footsteps = 4096);
  ~PatternGenerator();
  PatternGenerator(PatternGenerator&&) noexcept;
  PatternGenerator& operator=(PatternGenerator&&) noexcept;

  /// Appends a footstep (landing modification A applies at once). Not allowed after the walk
  /// has entered its final double support.
  void add_footstep(const Footstep& step);
  /// Replaces the requested landing pose of step i.
  ChangeStatus change_footstep(std::size_t i, const Pose2& landing);
  /// Re-times step i during the walk (step timing for a stepper or a planner): its single and
  /// double support become the given durations [s] (rounded to whole periods); later steps keep
  /// their durations and move by the difference. The COG generator's preview, the swing
  /// trajectory (time to go, t_offset, freeze window) and the footprint report follow at once.
  /// For the swinging step, single_support is its whole single support (elapsed + remaining):
  /// refused as Frozen inside the freeze window, as TooShort when the new time to touch-down would
  /// be shorter than the new freeze window plus min_remaining_swing. AlreadyLanded for a landed
  /// step (the double support in progress cannot change). Non-finite or non-positive durations
  /// throw InvalidArgument naming the field. Allocation-free when applied.
  ChangeStatus change_timing(std::size_t i, double single_support, double double_support);
  /// The swinging step's remaining single support becomes `remaining` [s] (change_timing on it,
  /// its double support unchanged). Throws InvalidArgument("remaining") when no step swings.
  ChangeStatus change_remaining_swing(double remaining);
  /// Reference shift for a controller that needs the plan to follow a disturbance (unused by
  /// default): at the next step() the COG generator's state moves toward this measured COM
  /// position and velocity (horizontal, world) with time constant >= 0.5 s
  /// (CogGenerator::shift_toward); call it every cycle with the measured state.
  void shift_reference_toward(const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity,
                              double time_constant);

  /// Runs one control cycle and returns its output (the state at time() after the cycle).
  const CycleOutput& step();
  /// The state at the current time (before any step: the initial posture at t = 0).
  const CycleOutput& output() const { return out_; }

  bool finished() const;
  double time() const;
  /// Non-empty when the walk could not continue (for example a swing sole stopped short of its
  /// landing); step() then holds the last posture. finished() with steps_completed() below the
  /// number of footsteps always comes with a non-empty failure().
  const std::string& failure() const { return failure_; }
  int steps_completed() const;
  const std::vector<RealizedFootstep>& footprints() const { return footprints_; }
  /// Every change of a commanded landing, when and why (landing_change_log.hpp).
  const LandingChangeLog& landing_changes() const;
  const FootstepPlan& plan() const;
  const RobotModel& model() const;
  const std::shared_ptr<const RobotModels>& models() const;
  const GeneratorSettings& settings() const { return settings_; }
  int qp_variables() const;
  int qp_equalities() const;
  int qp_inequalities() const;
  /// The in-process verdict, fed every row (row 0 at construction, then one per step()).
  /// Throws InvalidArgument("checks", ...) when GeneratorSettings::checks is false.
  const WalkChecks& checks() const;
  bool has_checks() const;

  /// Correction interface (docs/simulation.md): a controller's per-cycle waist offset, support
  /// sole tilt and held-sole offset shape a separate command, solved by the same QP with the
  /// same constraints on its own joint state; the generator's state, footprints and outputs stay
  /// the uncorrected reference (landing modification B sees only the uncorrected tasks).
  /// enable_corrections allocates the command stage (call it before the loop; later calls only
  /// replace nothing); set_corrections enables it with default settings if needed.
  void enable_corrections(const CommandSettings& settings = {});
  void set_corrections(const GeneratorCorrections& corrections);
  /// The command of the last cycle (the reference itself until corrections are enabled).
  const CommandOutput& command() const;

 private:
  void adopt_predictions();

  struct Impl;
  std::unique_ptr<Impl> impl_;
  GeneratorSettings settings_;
  CycleOutput out_;
  std::vector<RealizedFootstep> footprints_;
  std::string failure_;
};

}  // namespace legmotion
