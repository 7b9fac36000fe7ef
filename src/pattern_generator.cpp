// Fig. 2 wired one control cycle at a time (see pattern_generator.hpp and docs/pipeline.md).
#include "legmotion/pattern_generator.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "legmotion/cog/cog_generator.hpp"
#include "legmotion/generator_cycle.hpp"
#include "legmotion/geometry/convex_polygon.hpp"
#include "legmotion/input_bounds.hpp"
#include "legmotion/landing/landing_modifier.hpp"
#include "legmotion/model/robot_model.hpp"
#include "legmotion/model/robot_models.hpp"
#include "legmotion/swing/swing_trajectory.hpp"
#include "legmotion/verdict/walk_checks.hpp"

namespace legmotion {

namespace {

using Clock = std::chrono::steady_clock;
double elapsed_us(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

Eigen::Isometry3d ground_pose(const Pose2& p, double z = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.x, p.y, z);
  return T;
}

// Smallest surface distance over the collision pairs (the quantity of Fig. 7).
double min_pair_distance(const RobotModel& model, const LegKinematics& kin) {
  const auto& spheres = model.config().collision_spheres;
  double dmin = std::numeric_limits<double>::infinity();
  for (const auto& pr : model.collision_pairs()) {
    const double d = (kin.sphere_centers.col(pr.first) - kin.sphere_centers.col(pr.second)).norm() -
                     spheres[pr.first].radius - spheres[pr.second].radius;
    dmin = std::min(dmin, d);
  }
  return dmin;
}

}  // namespace

void GeneratorSettings::validate() const {
  auto positive = [](double v, const char* f) {
    if (!std::isfinite(v) || v <= 0.0) throw InvalidArgument(f, "must be a positive finite number");
  };
  // The scenario keys' bounds (input_bounds.hpp, docs/scenario-format.md): the API refuses what
  // the scenario loader refuses. A control period below 1 ms leaves the preview control's Riccati
  // iteration unconverged; a huge margin overflows the grown sole outline and the overlap
  // removal would silently do nothing (issue 11 items 2 and 5).
  if (!(control_period >= bounds::kMinControlPeriod && control_period <= bounds::kMaxControlPeriod)) {
    char got[32];
    std::snprintf(got, sizeof got, "%.6g", control_period);
    throw InvalidArgument("control_period", std::string("must be between 0.001 and 0.05 s, got ") + got + " s");
  }
  auto at_most = [](double v, double high, const char* f, const char* range) {
    if (!std::isfinite(v) || v <= 0.0 || v > high) throw InvalidArgument(f, std::string("must be in ") + range);
  };
  at_most(safety_distance, bounds::kMaxSafetyDistance, "safety_distance", "(0, 0.5] m");
  at_most(interaction_distance, bounds::kMaxInteractionDistance, "interaction_distance", "(0, 2] m");
  at_most(damping, bounds::kMaxDamping, "damping", "(0, 100] m/s");
  positive(landing_tolerance, "landing_tolerance");
  if (!std::isfinite(foot_margin) || foot_margin < 0.0 || foot_margin > bounds::kMaxFootMargin)
    throw InvalidArgument("foot_margin", "must be between 0 and 0.5 m");
  if (!std::isfinite(com_feedback) || com_feedback < 0.0 || com_feedback > bounds::kMaxComFeedback)
    throw InvalidArgument("com_feedback", "must be between 0 and 2");
  if (!std::isfinite(reach_speed_limit) || reach_speed_limit <= 0.0)
    throw InvalidArgument("reach_speed_limit", "must be positive");
  if (!std::isfinite(min_remaining_swing) || min_remaining_swing < 0.0 || min_remaining_swing > 10.0)
    throw InvalidArgument("min_remaining_swing", "must be between 0 and 10 s");
  if (!std::isfinite(reach_deadband) || reach_deadband < 0.0)
    throw InvalidArgument("reach_deadband", "must be non-negative");
  if (lookahead_cycles_per_step < 1 || lookahead_cycles_per_step > 100000)
    throw InvalidArgument("lookahead_cycles_per_step", "must be between 1 and 100000");
  if (lookahead_steps < 1 || lookahead_steps > 2) throw InvalidArgument("lookahead_steps", "must be 1 or 2");
  if (lookahead_max_runs < 1 || lookahead_max_runs > 3)
    throw InvalidArgument("lookahead_max_runs", "must be 1, 2 or 3");
  if (!std::isfinite(lookahead_tolerance) || lookahead_tolerance <= 0.0 || lookahead_tolerance > 0.05)
    throw InvalidArgument("lookahead_tolerance", "must be in (0, 0.05] m");
  if (interaction_distance <= safety_distance)
    throw InvalidArgument("interaction_distance", "must be larger than safety_distance");
  if (checks) check_limits.validate();
}

const char* to_string(ChangeStatus s) {
  switch (s) {
    case ChangeStatus::Applied: return "applied";
    case ChangeStatus::Frozen: return "frozen";
    case ChangeStatus::AlreadyLanded: return "already_landed";
    case ChangeStatus::TooShort: return "too_short";
  }
  return "unknown";
}

struct PatternGenerator::Impl {
  std::shared_ptr<const RobotModels> models;  // possibly shared with other generators
  const RobotModel& model;                     // models->kinematics()
  LegQp qp;
  ConvexPolygon sole[2];  // each foot's outline in its sole frame (RobotConfig::sole_polygon_of)
  CycleContext ctx;
  CycleState st;          // everything a cycle carries to the next (generator_cycle.hpp)
  CycleTrace trace;
  std::unique_ptr<WalkChecks> checks;  // the in-process verdict, null when disabled
  std::unique_ptr<LandingLookahead> lookahead;  // the landing prediction, null when disabled
  LandingChangeLog log;
  GeneratorSettings settings;  // the context's (stays with the Impl when the generator moves)
  double dt;

  std::unique_ptr<CorrectedCommand> command;  // the corrected command, once enabled
  mutable CommandOutput reference_command;    // command() before that: the reference

  Impl(std::shared_ptr<const RobotModels> m, const LegQpSettings& qs, const SwingSettings& ss)
      : models(std::move(m)),
        model(*models->kinematics()),
        qp(model, qs),
        sole{ConvexPolygon::from_points(models->config().sole_polygon_of(Side::Left)),
             ConvexPolygon::from_points(models->config().sole_polygon_of(Side::Right))},
        st(sole[0], sole[1], ss) {}

  double time() const { return st.time(dt); }
  CycleHooks hooks(PatternGenerator& g) {
    CycleHooks h;
    h.footprints = &g.footprints_;
    h.failure = &g.failure_;
    h.command = command.get();
    h.log = &log;
    return h;
  }
};

LegQpSettings GeneratorSettings::qp_settings() const {
  const GeneratorSettings& s = *this;
  LegQpSettings q;
  q.control_period = s.control_period;
  q.collision_avoidance = s.collision_avoidance;
  q.joint_limits = s.joint_limits;
  q.soft_waist_height = s.soft_waist_height;
  q.safety_distance = s.safety_distance;
  q.interaction_distance = s.interaction_distance;
  q.damping = s.damping;
  q.task_gain = 0.5 / s.control_period;
  q.waist_yaw_relaxation = s.waist_yaw_relaxation;
  q.waist_yaw_weight = s.waist_yaw_weight;
  return q;
}
SwingSettings GeneratorSettings::swing_settings() const {
  const GeneratorSettings& s = *this;
  SwingSettings w;
  w.control_period = s.control_period;
  w.foot_margin = s.foot_margin;
  w.t_offset_ratio = s.swing_offset_ratio;
  w.freeze_window_ratio = s.freeze_window_ratio;
  w.planner = s.minkowski_planner ? SwingPlanner::Minkowski : SwingPlanner::Straight;
  return w;
}

PatternGenerator::PatternGenerator(const RobotConfig& robot, const GeneratorSettings& settings,
                                   const Pose2& start_left, const Pose2& start_right,
                                   double initial_double_support, double final_double_support,
                                   std::size_t max_footsteps)
    : PatternGenerator(std::make_shared<const RobotModels>(robot, settings.checks), settings, start_left,
                       start_right, initial_double_support, final_double_support, max_footsteps) {}

PatternGenerator::PatternGenerator(std::shared_ptr<const RobotModels> models, const GeneratorSettings& settings,
                                   const Pose2& start_left, const Pose2& start_right,
                                   double initial_double_support, double final_double_support,
                                   std::size_t max_footsteps)
    : settings_(settings) {
  if (!models) throw InvalidArgument("models", "is null");
  if (settings.checks && !models->whole_body())
    throw InvalidArgument("models", "built without the whole-body model, which the checks need");
  const RobotConfig& robot = models->config();
  settings_.validate();
  const LegQpSettings qs = settings_.qp_settings();
  qs.validate();
  const SwingSettings ss = settings_.swing_settings();
  ss.validate();
  impl_.reset(new Impl(std::move(models), qs, ss));
  Impl& I = *impl_;
  I.dt = settings_.control_period;
  I.settings = settings_;
  I.ctx.model = &I.model;
  I.ctx.sole = I.sole;
  I.ctx.settings = &I.settings;
  I.ctx.dt = I.dt;
  // Durations are rounded to whole control periods here, once for every stage (footstep_plan.hpp).
  I.st.plan = FootstepPlan(start_left, start_right, initial_double_support, final_double_support, I.dt);
  I.st.plan.reserve(max_footsteps);
  footprints_.reserve(max_footsteps);
  I.st.kin.resize(I.model.n_spheres());
  I.st.q = robot.half_sitting;

  // Settle the initial posture on the start stance: left sole at start_left, right sole at
  // start_right, waist at the half-sitting height and orientation offset, placed so that the
  // whole-body COM stands above the stance centre (the midpoint of the feet's ZMP points,
  // RobotConfig::zmp_point_of: the COG generator starts at rest there). The COM moves with the
  // legs, so the waist is shifted by the remaining COM error and the posture settled again
  // (each round shrinks the error by about the legs' share of the mass).
  I.st.support = Side::Left;
  I.st.support_world = ground_pose(start_left);
  I.model.compute(I.st.q, Side::Left, I.st.kin);
  const Eigen::Isometry3d waist_hs = I.st.kin.waist_in_support;           // half-sitting, left frame
  const Eigen::Vector3d waist_from_com = waist_hs.translation() - I.st.kin.com;
  const Eigen::Isometry3d right_target = I.st.support_world.inverse() * ground_pose(start_right);
  const double mean_yaw = 0.5 * wrap_angle(start_right.yaw - start_left.yaw);
  const Eigen::Matrix3d Rmid = Eigen::AngleAxisd(mean_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector2d zl = robot.zmp_point_of(Side::Left), zr = robot.zmp_point_of(Side::Right);
  const Eigen::Vector3d stance_centre =
      0.5 * (Eigen::Vector3d(zl.x(), zl.y(), 0.0) + right_target * Eigen::Vector3d(zr.x(), zr.y(), 0.0));
  TaskReference wref, fref;
  wref.pose.linear() = Rmid;
  Eigen::Vector3d offset_xy = Rmid * waist_from_com;
  wref.pose.translation() << stance_centre.x() + offset_xy.x(), stance_centre.y() + offset_xy.y(),
      waist_hs.translation().z();
  fref.pose = right_target;
  I.st.qp_in.kinematics = &I.st.kin;
  I.st.qp_in.swing_relaxed = false;
  I.st.qp_in.swing_sole = fref;
  for (int round = 0; round < 4; ++round) {
    I.st.qp_in.waist = wref;
    for (int it = 0; it < 4000; ++it) {
      I.model.compute(I.st.q, Side::Left, I.st.kin);
      const double err = (I.st.kin.swing_sole_in_support.translation() - right_target.translation()).norm() +
                         (I.st.kin.waist_in_support.translation() - wref.pose.translation()).norm() +
                         (I.st.kin.swing_sole_in_support.linear() - right_target.linear()).norm() +
                         (I.st.kin.waist_in_support.linear() - Rmid).norm();
      if (err < 1e-10) break;
      I.st.qp_in.q = I.st.q;
      const LegQpResult& r = I.qp.solve(I.st.qp_in);
      if (r.status == QpStatus::HoldStill || r.status == QpStatus::InvalidInput) break;
      I.st.q += r.qdot * I.dt;
    }
    I.model.compute(I.st.q, Side::Left, I.st.kin);
    const Eigen::Vector2d com_error = (stance_centre - I.st.kin.com).head<2>();
    if (com_error.norm() < 1e-6) break;
    wref.pose.translation().head<2>() += com_error;
  }
  I.model.compute(I.st.q, Side::Left, I.st.kin);
  if ((I.st.kin.swing_sole_in_support.translation() - right_target.translation()).norm() > 1e-4)
    throw InvalidArgument("start", "the robot cannot stand on the start stance (the right sole stays " +
                                       std::to_string((I.st.kin.swing_sole_in_support.translation() -
                                                       right_target.translation()).norm()) +
                                       " m away)");
  I.st.held_other = I.st.kin.swing_sole_in_support;
  // A stance whose legs are already closer than d_s breaks the invariant before the first cycle
  // (and the dampers of Eq. 3 would demand a separation the fixed feet cannot give).
  const double d0 = min_pair_distance(I.model, I.st.kin);
  if (settings_.collision_avoidance && d0 < settings_.safety_distance)
    throw InvalidArgument("start", "the legs are " + std::to_string(d0) +
                                       " m apart in the start stance, closer than safety_distance (" +
                                       std::to_string(settings_.safety_distance) + " m)");

  // COG generator: starts at rest at the COG of the settled posture; the waist follows it with
  // the constant offset of this posture (Section II).
  const Eigen::Isometry3d waist_world = I.st.support_world * I.st.kin.waist_in_support;
  const Eigen::Vector3d com_world = I.st.support_world * I.st.kin.com;
  const double waist_yaw = std::atan2(waist_world.linear()(1, 0), waist_world.linear()(0, 0));
  const Eigen::Vector3d offset = Eigen::AngleAxisd(-waist_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                 (waist_world.translation() - com_world);
  CogSettings cs;
  cs.control_period = I.dt;
  cs.com_height = com_world.z();
  cs.validate();
  ZmpPoints zmp_points;
  zmp_points.point[index(Side::Left)] = zl;
  zmp_points.point[index(Side::Right)] = zr;
  I.st.cog.reset(new CogGenerator(&I.st.plan, cs, com_world, offset, waist_yaw, zmp_points));

  out_.t = 0.0;
  out_.phase = I.st.plan.phase_at(0.0);
  out_.q = I.st.q;
  out_.support = I.st.support;
  out_.double_support = true;
  out_.waist = waist_world;
  out_.sole[index(Side::Left)] = I.st.support_world;
  out_.sole[index(Side::Right)] = I.st.support_world * I.st.kin.swing_sole_in_support;
  out_.cog = I.st.cog->state().position;
  out_.zmp_ref = I.st.cog->state().zmp_ref;
  out_.zmp_plan = I.st.cog->state().zmp_plan;
  out_.waist_reference = I.st.cog->waist().position;
  out_.waist_yaw_reference = I.st.cog->waist().yaw;
  out_.swing_reference = out_.sole[index(Side::Right)].translation();
  out_.qp_status = QpStatus::Ok;
  out_.min_distance = min_pair_distance(I.model, I.st.kin);
  if (settings_.checks) {
    I.checks.reset(new WalkChecks(robot, I.models->whole_body(), I.dt, settings_.safety_distance,
                                  settings_.check_limits, 1 << 15, max_footsteps));
    I.checks->add(out_, I.st.plan);
  }
  I.log.reserve(64);
  if (settings_.landing_prediction && settings_.landing_modification)
    I.lookahead.reset(new LandingLookahead(I.ctx, I.st, qs, max_footsteps, settings_.lookahead_max_runs,
                                           settings_.lookahead_tolerance, settings_.lookahead_steps,
                                           settings_.lookahead_lateral_only));
}

PatternGenerator::~PatternGenerator() = default;
PatternGenerator::PatternGenerator(PatternGenerator&&) noexcept = default;
PatternGenerator& PatternGenerator::operator=(PatternGenerator&&) noexcept = default;

const FootstepPlan& PatternGenerator::plan() const { return impl_->st.plan; }
const RobotModel& PatternGenerator::model() const { return impl_->model; }
const std::shared_ptr<const RobotModels>& PatternGenerator::models() const { return impl_->models; }
double PatternGenerator::time() const { return impl_->time(); }
bool PatternGenerator::finished() const { return impl_->st.done || impl_->st.failed; }
int PatternGenerator::steps_completed() const { return impl_->st.landed; }
int PatternGenerator::qp_variables() const { return impl_->qp.n_variables(); }
int PatternGenerator::qp_equalities() const { return impl_->qp.n_equalities(); }
int PatternGenerator::qp_inequalities() const { return impl_->qp.n_inequalities(); }
bool PatternGenerator::has_checks() const { return static_cast<bool>(impl_->checks); }
const WalkChecks& PatternGenerator::checks() const {
  if (!impl_->checks) throw InvalidArgument("checks", "disabled in GeneratorSettings (checks = false)");
  return *impl_->checks;
}

void PatternGenerator::add_footstep(const Footstep& step) {
  Impl& I = *impl_;
  const std::string f = "footsteps[" + std::to_string(I.st.plan.size()) + "]";
  if (I.st.plan.size() >= footprints_.capacity())
    throw InvalidArgument(f, "more footsteps than max_footsteps (" + std::to_string(footprints_.capacity()) + ")");
  if (!I.st.plan.empty() && I.st.plan[I.st.plan.size() - 1].side == step.side)
    throw InvalidArgument(f + ".side", "repeats the side of the previous footstep (sides must alternate)");
  if (I.st.plan.phase_at(I.time()).kind == PhaseInfo::Kind::FinalDouble && I.st.cycle > 0)
    throw InvalidArgument(f, "the walk has already entered its final double support");
  I.st.plan.push_back(step);
  RealizedFootstep r;
  r.step = static_cast<int>(I.st.plan.size() - 1);
  r.side = step.side;
  r.given = step.pose;
  r.realized = step.pose;
  r.landing_time = I.st.plan.landing_time(I.st.plan.size() - 1);
  footprints_.push_back(r);
  CycleHooks h = I.hooks(*this);
  const std::size_t i = I.st.plan.size() - 1;
  if (refresh_overlap(I.ctx, I.st.plan, i, &h))
    I.log.record(I.time(), I.dt, static_cast<int>(i), LandingCause::Overlap, step.pose, I.st.plan[i].pose,
                 I.st.plan.landing_time(i));
  I.st.cog->notify_plan_changed();
  if (I.lookahead) I.lookahead->request(I.st.cycle, true);
  // Rows of the whole timeline (and a margin), and the landing-change log, so that no cycle
  // allocates.
  if (I.checks) I.checks->reserve(static_cast<std::size_t>(std::ceil(I.st.plan.end_time() / I.dt)) + 16);
  if (I.log.entries().capacity() < 16 * I.st.plan.size() + 64) I.log.reserve(32 * I.st.plan.size() + 64);
}

ChangeStatus PatternGenerator::change_footstep(std::size_t i, const Pose2& landing) {
  Impl& I = *impl_;
  if (i >= I.st.plan.size()) throw InvalidArgument("footsteps[" + std::to_string(i) + "]", "no such footstep");
  if (static_cast<int>(i) < I.st.landed) return ChangeStatus::AlreadyLanded;
  const bool is_swinging = static_cast<int>(i) == I.st.swinging;
  if (is_swinging && I.st.swing.frozen()) return ChangeStatus::Frozen;
  const Pose2 before = I.st.plan[i].pose;
  I.st.plan.set_landing(i, landing);
  footprints_[i].given = landing;
  footprints_[i].by_overlap = footprints_[i].by_reach = footprints_[i].by_prediction = false;
  CycleHooks h = I.hooks(*this);
  refresh_overlap(I.ctx, I.st.plan, i, &h);
  I.log.record(I.time(), I.dt, static_cast<int>(i), LandingCause::Request, before, I.st.plan[i].pose,
               I.st.plan.landing_time(i));
  if (is_swinging) I.st.swing.set_landing(I.st.plan[i].pose);
  refresh_overlap(I.ctx, I.st.plan, i + 1, &h);  // the next step stands beside this one
  I.st.cog->notify_plan_changed();
  if (I.lookahead) I.lookahead->request(I.st.cycle, true);
  out_.footprints_changed = true;
  return ChangeStatus::Applied;
}

const LandingChangeLog& PatternGenerator::landing_changes() const { return impl_->log; }

ChangeStatus PatternGenerator::change_timing(std::size_t i, double single_support, double double_support) {
  Impl& I = *impl_;
  if (i >= I.st.plan.size()) throw InvalidArgument("footsteps[" + std::to_string(i) + "]", "no such footstep");
  if (!(std::isfinite(single_support) && single_support > 0.0))
    throw InvalidArgument("footsteps[" + std::to_string(i) + "].single_support", "must be a positive finite number");
  if (!(std::isfinite(double_support) && double_support > 0.0))
    throw InvalidArgument("footsteps[" + std::to_string(i) + "].double_support", "must be a positive finite number");
  // The plan's bounds (input_bounds.hpp), checked before the swing is re-timed.
  if (single_support > bounds::kMaxSingleSupport)
    throw InvalidArgument("footsteps[" + std::to_string(i) + "].single_support", "must be at most 60 s");
  if (double_support > bounds::kMaxPhase)
    throw InvalidArgument("footsteps[" + std::to_string(i) + "].double_support", "must be at most 60 s");
  if (static_cast<int>(i) < I.st.landed) return ChangeStatus::AlreadyLanded;
  const bool is_swinging = static_cast<int>(i) == I.st.swinging;
  if (is_swinging) {
    if (I.st.swing.frozen()) return ChangeStatus::Frozen;
    // The swing and the plan round the same way: whole periods from the swing's start.
    if (!I.st.swing.set_duration(single_support, settings_.min_remaining_swing)) return ChangeStatus::TooShort;
  }
  I.st.plan.set_timing(i, single_support, double_support);
  for (std::size_t j = i; j < I.st.plan.size(); ++j) footprints_[j].landing_time = I.st.plan.landing_time(j);
  I.st.cog->notify_plan_changed();
  if (I.lookahead) I.lookahead->request(I.st.cycle, false);  // the timing changes what is reachable
  if (I.checks) I.checks->reserve(static_cast<std::size_t>(std::ceil(I.st.plan.end_time() / I.dt)) + 16);
  out_.footprints_changed = true;
  return ChangeStatus::Applied;
}

ChangeStatus PatternGenerator::change_remaining_swing(double remaining) {
  Impl& I = *impl_;
  if (I.st.swinging < 0 || !I.st.swing.active() || I.st.swing.finished())
    throw InvalidArgument("remaining", "no step is swinging");
  if (!(std::isfinite(remaining) && remaining > 0.0))
    throw InvalidArgument("remaining", "must be a positive finite number");
  const std::size_t i = static_cast<std::size_t>(I.st.swinging);
  const double elapsed = I.time() - I.st.plan.step_start(i);
  return change_timing(i, elapsed + remaining, I.st.plan[i].double_support);
}

void PatternGenerator::shift_reference_toward(const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity,
                                              double time_constant) {
  impl_->st.cog->shift_toward(com, com_velocity, time_constant);
}

void PatternGenerator::enable_corrections(const CommandSettings& settings) {
  Impl& I = *impl_;
  if (I.command) return;
  I.command.reset(new CorrectedCommand(I.model, settings_.qp_settings(), settings, I.st.q, I.st.support, I.st.support_world));
}

void PatternGenerator::set_corrections(const GeneratorCorrections& c) {
  c.validate();
  if (!impl_->command) enable_corrections();
  impl_->command->set_corrections(c);
}

const CommandOutput& PatternGenerator::command() const {
  const Impl& I = *impl_;
  if (I.command) return I.command->output();
  CommandOutput& m = I.reference_command;
  m.q = out_.q;
  m.qdot = out_.qdot;
  m.waist = out_.waist;
  m.sole[0] = out_.sole[0];
  m.sole[1] = out_.sole[1];
  m.min_distance = out_.min_distance;
  m.qp_status = out_.qp_status;
  return m;
}

// The landings the look-ahead's last run ended with become the commanded ones (Sec. V-B's result,
// known a swing ahead): through landing modification A, into the swing trajectory when the step
// is swinging and not frozen, into the COG generator's preview window.
void PatternGenerator::adopt_predictions() {
  Impl& I = *impl_;
  LandingLookahead& la = *I.lookahead;
  CycleHooks h = I.hooks(*this);
  LookaheadInfo& info = out_.lookahead;
  const double tn = I.time();
  bool changed = false;
  for (int k = 0; k < la.n_estimates(); ++k) {
    const LandingLookahead::Estimate& e = la.estimate(k);
    if (!e.valid || e.step < I.st.landed || e.step >= static_cast<int>(I.st.plan.size())) continue;
    const std::size_t j = static_cast<std::size_t>(e.step);
    const bool swinging = e.step == I.st.swinging;
    if (swinging && I.st.swing.frozen()) continue;
    const Pose2 before = I.st.plan[j].pose;
    const Pose2 want = e.landing;
    if (std::hypot(want.x - before.x, want.y - before.y) < la.tolerance()) continue;
    I.st.plan.set_landing(j, want);
    refresh_overlap(I.ctx, I.st.plan, j, &h);
    if (swinging) I.st.swing.set_landing(I.st.plan[j].pose);
    const Pose2 after = I.st.plan[j].pose;
    RealizedFootstep& fp = footprints_[j];
    fp.realized = after;
    fp.by_reach = fp.by_prediction = true;
    I.log.record(tn, I.dt, e.step, LandingCause::Prediction, before, after, I.st.plan.landing_time(j));
    const Pose2 next_before = j + 1 < I.st.plan.size() ? I.st.plan[j + 1].pose : Pose2{};
    if (refresh_overlap(I.ctx, I.st.plan, j + 1, &h))
      I.log.record(tn, I.dt, e.step + 1, LandingCause::Overlap, next_before, I.st.plan[j + 1].pose,
                   I.st.plan.landing_time(j + 1));
    info.correction = std::max(info.correction, std::hypot(after.x - before.x, after.y - before.y));
    ++info.adopted_steps;
    changed = true;
  }
  if (changed) {
    I.st.cog->notify_plan_changed();
    info.adopted = true;
    info.latency = I.st.cycle - la.requested_at();
    out_.footprints_changed = true;
  }
}

const CycleOutput& PatternGenerator::step() {
  Impl& I = *impl_;
  out_.footprints_changed = false;
  if (I.st.done || I.st.failed) return out_;
  CycleHooks h = I.hooks(*this);
  CycleTrace& tr = I.trace;
  run_cycle(I.ctx, I.st, I.qp, &h, tr);
  if (tr.stopped) return out_;
  const LegQpResult& r = *tr.result;
  if (h.footprints_changed) out_.footprints_changed = true;

  out_.t = I.time();
  out_.phase = I.st.plan.phase_at(out_.t + 1e-7);
  out_.support = I.st.support;
  out_.double_support = !out_.phase.single();
  out_.q = I.st.q;
  out_.qdot = r.qdot;
  out_.waist = I.st.support_world * I.st.kin.waist_in_support;
  out_.sole[index(I.st.support)] = I.st.support_world;
  out_.sole[index(other(I.st.support))] = I.st.support_world * I.st.kin.swing_sole_in_support;
  out_.cog = I.st.cog->state().position;
  out_.zmp_ref = I.st.cog->state().zmp_ref;
  out_.zmp_plan = I.st.cog->state().zmp_plan;
  out_.waist_reference = tr.waist_target;
  out_.swing_reference = tr.swing_reference;
  out_.relaxation = r.e;
  out_.waist_yaw_reference = tr.waist_yaw;
  out_.waist_yaw_relaxation = r.e_yaw;
  out_.qp_fallback_stage = r.fallback_stage;
  out_.swing_yaw_relaxation = r.e_swing_yaw;
  out_.qp_status = r.status;
  out_.min_distance = min_pair_distance(I.model, I.st.kin);
  const auto t6 = Clock::now();

  // ---- the in-process verdict of this row
  if (I.checks) I.checks->add(out_, I.st.plan);
  const auto t7 = Clock::now();

  // ---- the landing look-ahead (issue 13): a swing that started this cycle sets its landing;
  // the shadow runs at most lookahead_cycles_per_step cycles here, the rest in the next cycles.
  LookaheadInfo& info = out_.lookahead;
  info = LookaheadInfo{};
  if (I.lookahead) {
    LandingLookahead& la = *I.lookahead;
      if (tr.swing_started) la.request(I.st.cycle, false);
    info.residual = la.residual();
    int budget = settings_.lookahead_cycles_per_step;
    for (int round = 0; round < 2 * settings_.lookahead_max_runs + 2 && (la.pending() || la.running()); ++round) {
      int used = 0;
      const LandingLookahead::Status status = la.work(I.st, footprints_, budget, used);
      budget -= used;
      info.shadow_cycles += used;
      if (status == LandingLookahead::Status::RunCompleted) {
        ++info.runs_completed;
        info.residual = la.residual();
        if (la.residual() >= la.tolerance()) adopt_predictions();
        la.next(I.st);
      }
      if (la.job_finished()) {
        info.finished = true;
        info.converged = la.converged();
        info.non_contracting = la.non_contracting();
        la.clear_job_finished();
      }
      if (status == LandingLookahead::Status::Running || budget <= 0) break;
    }
    info.running = la.running() || la.pending();
    info.run = la.run();
  }
  const auto t8 = Clock::now();

  const auto* t = tr.t;
  out_.time_us.swing = elapsed_us(t[0], t[1]) + elapsed_us(t[2], t[3]);
  out_.time_us.cog = elapsed_us(t[1], t[2]);
  out_.time_us.qp = elapsed_us(t[3], t[4]);
  out_.time_us.landing = elapsed_us(t[5], t[6]);
  out_.time_us.kinematics = elapsed_us(t[6], t6);
  out_.time_us.checks = I.checks ? elapsed_us(t6, t7) : 0.0;
  out_.time_us.lookahead = I.lookahead ? elapsed_us(t7, t8) : 0.0;
  out_.time_us.total = elapsed_us(t[0], t8) - elapsed_us(t[4], t[5]);
  return out_;
}

}  // namespace legmotion
