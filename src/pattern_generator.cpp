// Fig. 2 wired one control cycle at a time (see pattern_generator.hpp and docs/pipeline.md).
#include "legmotion/pattern_generator.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include "legmotion/cog/cog_generator.hpp"
#include "legmotion/geometry/convex_polygon.hpp"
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

Pose2 to_pose2(const Eigen::Isometry3d& T) {
  return Pose2{T.translation().x(), T.translation().y(), std::atan2(T.linear()(1, 0), T.linear()(0, 0))};
}

bool same_pose(const Pose2& a, const Pose2& b) {
  return std::abs(a.x - b.x) < 1e-9 && std::abs(a.y - b.y) < 1e-9 && std::abs(wrap_angle(a.yaw - b.yaw)) < 1e-9;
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

// A world reference (pose + twist) seen from the fixed support sole S.
TaskReference in_support(const Eigen::Isometry3d& S, const Eigen::Vector3d& p, double yaw,
                         const Eigen::Vector3d& v, double yaw_rate) {
  TaskReference r;
  const Eigen::Matrix3d Rt = S.linear().transpose();
  r.pose.linear() = Rt * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  r.pose.translation() = Rt * (p - S.translation());
  r.velocity.head<3>() = Rt * v;
  r.velocity.tail<3>() = Rt * Eigen::Vector3d(0.0, 0.0, yaw_rate);
  return r;
}

}  // namespace

void GeneratorSettings::validate() const {
  auto positive = [](double v, const char* f) {
    if (!std::isfinite(v) || v <= 0.0) throw InvalidArgument(f, "must be a positive finite number");
  };
  positive(control_period, "control_period");
  positive(safety_distance, "safety_distance");
  positive(interaction_distance, "interaction_distance");
  positive(damping, "damping");
  positive(landing_tolerance, "landing_tolerance");
  // Bounded like the scenario key (docs/scenario-format.md): a huge margin overflows the grown
  // sole outline and the overlap removal would silently do nothing (issue 11 item 5).
  if (!std::isfinite(foot_margin) || foot_margin < 0.0 || foot_margin > 0.5)
    throw InvalidArgument("foot_margin", "must be between 0 and 0.5 m");
  if (!std::isfinite(com_feedback) || com_feedback < 0.0 || com_feedback > 2.0)
    throw InvalidArgument("com_feedback", "must be between 0 and 2");
  if (!std::isfinite(reach_speed_limit) || reach_speed_limit <= 0.0)
    throw InvalidArgument("reach_speed_limit", "must be positive");
  if (!std::isfinite(min_remaining_swing) || min_remaining_swing < 0.0 || min_remaining_swing > 10.0)
    throw InvalidArgument("min_remaining_swing", "must be between 0 and 10 s");
  if (!std::isfinite(reach_deadband) || reach_deadband < 0.0)
    throw InvalidArgument("reach_deadband", "must be non-negative");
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
  FootstepPlan plan;
  ConvexPolygon sole[2];  // each foot's outline in its sole frame (RobotConfig::sole_polygon_of)
  SwingTrajectory swing;
  std::unique_ptr<CogGenerator> cog;
  std::unique_ptr<WalkChecks> checks;  // the in-process verdict, null when disabled
  LegKinematics kin;
  LegQpInput qp_in;
  double dt;
  long cycle = 0;
  Vector12 q;
  Side support = Side::Left;           // frame of the QP (and of kin)
  Eigen::Isometry3d support_world;     // world pose of that sole: fixed while it stands
  Eigen::Isometry3d held_other;        // the other sole in the support frame, while it stands
  int swinging = -1;                   // step being swung, -1 none

  std::unique_ptr<CorrectedCommand> command;  // the corrected command, once enabled
  mutable CommandOutput reference_command;    // command() before that: the reference

  int landed = 0;                      // steps completed
  bool failed = false;
  bool done = false;

  Impl(std::shared_ptr<const RobotModels> m, const LegQpSettings& qs, const SwingSettings& ss)
      : models(std::move(m)),
        model(*models->kinematics()),
        qp(model, qs),
        sole{ConvexPolygon::from_points(models->config().sole_polygon_of(Side::Left)),
             ConvexPolygon::from_points(models->config().sole_polygon_of(Side::Right))},
        swing(sole[0], sole[1], ss) {}

  double time() const { return static_cast<double>(cycle) * dt; }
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
  // Durations are rounded to whole control periods here, once for every stage (footstep_plan.hpp).
  I.plan = FootstepPlan(start_left, start_right, initial_double_support, final_double_support, I.dt);
  I.plan.reserve(max_footsteps);
  footprints_.reserve(max_footsteps);
  I.kin.resize(I.model.n_spheres());
  I.q = robot.half_sitting;

  // Settle the initial posture on the start stance: left sole at start_left, right sole at
  // start_right, waist at the half-sitting height and orientation offset, placed so that the
  // whole-body COM stands above the stance centre (the midpoint of the feet's ZMP points,
  // RobotConfig::zmp_point_of: the COG generator starts at rest there). The COM moves with the
  // legs, so the waist is shifted by the remaining COM error and the posture settled again
  // (each round shrinks the error by about the legs' share of the mass).
  I.support = Side::Left;
  I.support_world = ground_pose(start_left);
  I.model.compute(I.q, Side::Left, I.kin);
  const Eigen::Isometry3d waist_hs = I.kin.waist_in_support;           // half-sitting, left frame
  const Eigen::Vector3d waist_from_com = waist_hs.translation() - I.kin.com;
  const Eigen::Isometry3d right_target = I.support_world.inverse() * ground_pose(start_right);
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
  I.qp_in.kinematics = &I.kin;
  I.qp_in.swing_relaxed = false;
  I.qp_in.swing_sole = fref;
  for (int round = 0; round < 4; ++round) {
    I.qp_in.waist = wref;
    for (int it = 0; it < 4000; ++it) {
      I.model.compute(I.q, Side::Left, I.kin);
      const double err = (I.kin.swing_sole_in_support.translation() - right_target.translation()).norm() +
                         (I.kin.waist_in_support.translation() - wref.pose.translation()).norm() +
                         (I.kin.swing_sole_in_support.linear() - right_target.linear()).norm() +
                         (I.kin.waist_in_support.linear() - Rmid).norm();
      if (err < 1e-10) break;
      I.qp_in.q = I.q;
      const LegQpResult& r = I.qp.solve(I.qp_in);
      if (r.status == QpStatus::HoldStill || r.status == QpStatus::InvalidInput) break;
      I.q += r.qdot * I.dt;
    }
    I.model.compute(I.q, Side::Left, I.kin);
    const Eigen::Vector2d com_error = (stance_centre - I.kin.com).head<2>();
    if (com_error.norm() < 1e-6) break;
    wref.pose.translation().head<2>() += com_error;
  }
  I.model.compute(I.q, Side::Left, I.kin);
  if ((I.kin.swing_sole_in_support.translation() - right_target.translation()).norm() > 1e-4)
    throw InvalidArgument("start", "the robot cannot stand on the start stance (the right sole stays " +
                                       std::to_string((I.kin.swing_sole_in_support.translation() -
                                                       right_target.translation()).norm()) +
                                       " m away)");
  I.held_other = I.kin.swing_sole_in_support;
  // A stance whose legs are already closer than d_s breaks the invariant before the first cycle
  // (and the dampers of Eq. 3 would demand a separation the fixed feet cannot give).
  const double d0 = min_pair_distance(I.model, I.kin);
  if (settings_.collision_avoidance && d0 < settings_.safety_distance)
    throw InvalidArgument("start", "the legs are " + std::to_string(d0) +
                                       " m apart in the start stance, closer than safety_distance (" +
                                       std::to_string(settings_.safety_distance) + " m)");

  // COG generator: starts at rest at the COG of the settled posture; the waist follows it with
  // the constant offset of this posture (Section II).
  const Eigen::Isometry3d waist_world = I.support_world * I.kin.waist_in_support;
  const Eigen::Vector3d com_world = I.support_world * I.kin.com;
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
  I.cog.reset(new CogGenerator(&I.plan, cs, com_world, offset, waist_yaw, zmp_points));

  out_.t = 0.0;
  out_.phase = I.plan.phase_at(0.0);
  out_.q = I.q;
  out_.support = I.support;
  out_.double_support = true;
  out_.waist = waist_world;
  out_.sole[index(Side::Left)] = I.support_world;
  out_.sole[index(Side::Right)] = I.support_world * I.kin.swing_sole_in_support;
  out_.cog = I.cog->state().position;
  out_.zmp_ref = I.cog->state().zmp_ref;
  out_.zmp_plan = I.cog->state().zmp_plan;
  out_.waist_reference = I.cog->waist().position;
  out_.waist_yaw_reference = I.cog->waist().yaw;
  out_.swing_reference = out_.sole[index(Side::Right)].translation();
  out_.qp_status = QpStatus::Ok;
  out_.min_distance = min_pair_distance(I.model, I.kin);
  if (settings_.checks) {
    I.checks.reset(new WalkChecks(robot, I.models->whole_body(), I.dt, settings_.safety_distance,
                                  settings_.check_limits, 1 << 15, max_footsteps));
    I.checks->add(out_, I.plan);
  }
}

PatternGenerator::~PatternGenerator() = default;
PatternGenerator::PatternGenerator(PatternGenerator&&) noexcept = default;
PatternGenerator& PatternGenerator::operator=(PatternGenerator&&) noexcept = default;

const FootstepPlan& PatternGenerator::plan() const { return impl_->plan; }
const RobotModel& PatternGenerator::model() const { return impl_->model; }
const std::shared_ptr<const RobotModels>& PatternGenerator::models() const { return impl_->models; }
double PatternGenerator::time() const { return impl_->time(); }
bool PatternGenerator::finished() const { return impl_->done || impl_->failed; }
int PatternGenerator::steps_completed() const { return impl_->landed; }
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
  const std::string f = "footsteps[" + std::to_string(I.plan.size()) + "]";
  if (I.plan.size() >= footprints_.capacity())
    throw InvalidArgument(f, "more footsteps than max_footsteps (" + std::to_string(footprints_.capacity()) + ")");
  if (!I.plan.empty() && I.plan[I.plan.size() - 1].side == step.side)
    throw InvalidArgument(f + ".side", "repeats the side of the previous footstep (sides must alternate)");
  if (I.plan.phase_at(I.time()).kind == PhaseInfo::Kind::FinalDouble && I.cycle > 0)
    throw InvalidArgument(f, "the walk has already entered its final double support");
  I.plan.push_back(step);
  RealizedFootstep r;
  r.step = static_cast<int>(I.plan.size() - 1);
  r.side = step.side;
  r.given = step.pose;
  r.realized = step.pose;
  r.landing_time = I.plan.landing_time(I.plan.size() - 1);
  footprints_.push_back(r);
  refresh_overlap(I.plan.size() - 1);
  I.cog->notify_plan_changed();
  // Rows of the whole timeline (and a margin), so that no cycle allocates.
  if (I.checks) I.checks->reserve(static_cast<std::size_t>(std::ceil(I.plan.end_time() / I.dt)) + 16);
}

// Landing modification A (Section V-A) of step i against the foot it is placed beside: where
// step i-1 lands (or the start stance).
void PatternGenerator::refresh_overlap(std::size_t i) {
  Impl& I = *impl_;
  if (!settings_.landing_modification || i >= I.plan.size()) return;
  const Footstep& st = I.plan[i];
  const Pose2 support = I.plan.foot_before_step(i, other(st.side));
  const OverlapResult r = resolve_overlap(support, st.pose, I.sole[index(other(st.side))], I.sole[index(st.side)],
                                          settings_.foot_margin, st.side);
  if (r.modified) {
    I.plan.set_landing(i, r.landing);
    footprints_[i].by_overlap = true;
  }
  footprints_[i].realized = I.plan[i].pose;
}

// The support sole is the frame of the QP; when the other foot becomes the support, its world
// pose is taken from the kinematics (it stands still, so the world trajectory stays continuous).
void PatternGenerator::switch_support(Side s) {
  Impl& I = *impl_;
  if (s == I.support) return;
  I.support_world = I.support_world * I.kin.swing_sole_in_support;
  I.support = s;
  I.model.compute(I.q, I.support, I.kin);
  I.held_other = I.kin.swing_sole_in_support;
}

ChangeStatus PatternGenerator::change_footstep(std::size_t i, const Pose2& landing) {
  Impl& I = *impl_;
  if (i >= I.plan.size()) throw InvalidArgument("footsteps[" + std::to_string(i) + "]", "no such footstep");
  if (static_cast<int>(i) < I.landed) return ChangeStatus::AlreadyLanded;
  const bool is_swinging = static_cast<int>(i) == I.swinging;
  if (is_swinging && I.swing.frozen()) return ChangeStatus::Frozen;
  I.plan.set_landing(i, landing);
  footprints_[i].given = landing;
  footprints_[i].by_overlap = footprints_[i].by_reach = false;
  refresh_overlap(i);
  if (is_swinging) I.swing.set_landing(I.plan[i].pose);
  refresh_overlap(i + 1);  // the next step stands beside this one
  I.cog->notify_plan_changed();
  out_.footprints_changed = true;
  return ChangeStatus::Applied;
}

ChangeStatus PatternGenerator::change_timing(std::size_t i, double single_support, double double_support) {
  Impl& I = *impl_;
  if (i >= I.plan.size()) throw InvalidArgument("footsteps[" + std::to_string(i) + "]", "no such footstep");
  if (!(std::isfinite(single_support) && single_support > 0.0))
    throw InvalidArgument("footsteps[" + std::to_string(i) + "].single_support", "must be a positive finite number");
  if (!(std::isfinite(double_support) && double_support > 0.0))
    throw InvalidArgument("footsteps[" + std::to_string(i) + "].double_support", "must be a positive finite number");
  if (single_support > 3600.0 || double_support > 3600.0)
    throw InvalidArgument("footsteps[" + std::to_string(i) + "]", "durations of at most one hour");
  if (static_cast<int>(i) < I.landed) return ChangeStatus::AlreadyLanded;
  const bool is_swinging = static_cast<int>(i) == I.swinging;
  if (is_swinging) {
    if (I.swing.frozen()) return ChangeStatus::Frozen;
    // The swing and the plan round the same way: whole periods from the swing's start.
    if (!I.swing.set_duration(single_support, settings_.min_remaining_swing)) return ChangeStatus::TooShort;
  }
  I.plan.set_timing(i, single_support, double_support);
  for (std::size_t j = i; j < I.plan.size(); ++j) footprints_[j].landing_time = I.plan.landing_time(j);
  I.cog->notify_plan_changed();
  if (I.checks) I.checks->reserve(static_cast<std::size_t>(std::ceil(I.plan.end_time() / I.dt)) + 16);
  out_.footprints_changed = true;
  return ChangeStatus::Applied;
}

ChangeStatus PatternGenerator::change_remaining_swing(double remaining) {
  Impl& I = *impl_;
  if (I.swinging < 0 || !I.swing.active() || I.swing.finished())
    throw InvalidArgument("remaining", "no step is swinging");
  if (!(std::isfinite(remaining) && remaining > 0.0))
    throw InvalidArgument("remaining", "must be a positive finite number");
  const std::size_t i = static_cast<std::size_t>(I.swinging);
  const double elapsed = I.time() - I.plan.step_start(i);
  return change_timing(i, elapsed + remaining, I.plan[i].double_support);
}

void PatternGenerator::shift_reference_toward(const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity,
                                              double time_constant) {
  impl_->cog->shift_toward(com, com_velocity, time_constant);
}

void PatternGenerator::enable_corrections(const CommandSettings& settings) {
  Impl& I = *impl_;
  if (I.command) return;
  I.command.reset(new CorrectedCommand(I.model, settings_.qp_settings(), settings, I.q, I.support, I.support_world));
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

const CycleOutput& PatternGenerator::step() {
  Impl& I = *impl_;
  out_.footprints_changed = false;
  if (I.done || I.failed) return out_;
  const auto t0 = Clock::now();
  const double t = I.time();
  const PhaseInfo mid = I.plan.phase_at(t + 0.5 * I.dt);

  // ---- support switch and swing start (Sec. IV): the first cycle of a single support
  if (mid.single() && I.swinging != mid.step) {
    if (I.swinging >= 0) {  // cannot happen with whole-period phases; never walk on past a missed landing
      I.failed = true;
      failure_ = "step " + std::to_string(I.swinging) + " never touched down (its single support ended between cycles)";
      return out_;
    }
    const Footstep& st = I.plan[mid.step];
    switch_support(other(st.side));
    refresh_overlap(mid.step);
    const Pose2 support2 = to_pose2(I.support_world);
    const Pose2 start2 = to_pose2(I.support_world * I.kin.swing_sole_in_support);
    const double duration = std::round((I.plan.landing_time(mid.step) - t) / I.dt) * I.dt;
    I.swing.start(st.side, support2, start2, I.plan[mid.step].pose, duration, st.step_height);
    I.swinging = mid.step;
  }
  const auto t1 = Clock::now();

  // ---- COG generator (Sec. II): waist reference
  I.cog->update();
  const WaistReference& w = I.cog->waist();
  const auto t2 = Clock::now();

  // ---- swing-leg generator (Sec. IV) or the standing foot
  const bool single = mid.single();
  TaskReference swing_ref;
  if (single) {
    const SwingReference& s = I.swing.update();
    swing_ref = in_support(I.support_world, s.position, s.yaw, s.velocity, s.yaw_rate);
    out_.swing_reference = s.position;
  } else {
    swing_ref.pose = I.held_other;
    swing_ref.velocity.setZero();
    out_.swing_reference = (I.support_world * I.held_other).translation();
  }
  Eigen::Vector3d waist_target = w.position;
  if (settings_.com_feedback > 0.0) {
    // The whole-body COM (from the kinematics of this cycle's start) follows the COG generator's
    // COG: the waist target moves by the horizontal COM error.
    const Eigen::Vector3d com_world = I.support_world * I.kin.com;
    waist_target.head<2>() += settings_.com_feedback * (I.cog->state().position - com_world).head<2>();
  }
  I.qp_in.waist = in_support(I.support_world, waist_target, w.yaw, w.velocity, w.yaw_rate);
  const auto t3 = Clock::now();

  // ---- constraint solver (Sec. III, Eq. 7-9)
  I.qp_in.kinematics = &I.kin;
  I.qp_in.q = I.q;
  I.qp_in.swing_sole = swing_ref;
  I.qp_in.swing_relaxed = single;
  I.qp_in.single_support_phase = single ? I.swing.phase() : 0.0;
  const LegQpResult& r = I.qp.solve(I.qp_in);
  I.q += r.qdot * I.dt;
  const auto t4 = Clock::now();
  // The corrected command on this cycle's tasks, before landing modification B (timed apart).
  if (I.command) I.command->update(I.qp_in, I.support, I.support_world, !single);
  const auto t4c = Clock::now();

  // ---- landing modification B (Eq. 10-11), then A again on the moved landing
  // Applied in the final approach of the swing (Algorithm 1's target has reached the landing):
  // earlier, e mostly measures transient detours around the support leg, which the stiff end
  // of the swing takes back, and must not move the footprint (docs/pipeline.md).
  if (single && settings_.landing_modification && I.swing.remaining() <= I.swing.t_offset() + 1e-9) {
    Eigen::Vector2d e = r.e.head<2>();
    for (int k = 0; k < 2; ++k) {
      const double a = std::abs(e[k]) - settings_.reach_deadband;
      e[k] = a > 0.0 ? std::copysign(a, e[k]) : 0.0;
    }
    // Bounded rate: e grows with the pose error (K x displacement), and a landing that jumps
    // ahead of the swing reference would make the reference chase it.
    const double en = e.norm();
    if (en > settings_.reach_speed_limit) e *= settings_.reach_speed_limit / en;
    if (e.squaredNorm() > 0.0) {
      const std::size_t i = static_cast<std::size_t>(I.swinging);
      const Pose2 moved = apply_relaxation_feedback(I.plan[i].pose, to_pose2(I.support_world).yaw, e, I.dt);
      const OverlapResult ov =
          resolve_overlap(to_pose2(I.support_world), moved, I.sole[index(other(I.plan[i].side))],
                          I.sole[index(I.plan[i].side)], settings_.foot_margin, I.plan[i].side);
      I.plan.set_landing(i, ov.landing);
      I.swing.correct_landing(ov.landing);
      footprints_[i].by_reach = true;
      footprints_[i].by_overlap = footprints_[i].by_overlap || ov.modified;
      footprints_[i].realized = ov.landing;
      refresh_overlap(i + 1);
      I.cog->notify_plan_changed();
      out_.footprints_changed = true;
    }
  }
  const auto t5 = Clock::now();

  // ---- the new state: kinematics at q (reused by the next cycle), outputs
  ++I.cycle;
  const double tn = I.time();
  I.model.compute(I.q, I.support, I.kin);
  const PhaseInfo now = I.plan.phase_at(tn + 1e-7);
  if (single && !now.single()) {  // touch-down of the swing foot
    const std::size_t i = static_cast<std::size_t>(I.swinging);
    const Eigen::Isometry3d landed_world = I.support_world * I.kin.swing_sole_in_support;
    const Pose2 want = I.plan[i].pose;
    const double miss = std::hypot(landed_world.translation().x() - want.x, landed_world.translation().y() - want.y);
    footprints_[i].realized = want;
    footprints_[i].landed = true;
    // Within the tolerance, the footprint is where the sole stands: a sole held back by the
    // constraints at the very end (e below the reach dead band) lands up to about a millimetre
    // short, and the plan, the ZMP reference and the next step's overlap check follow the sole.
    const Pose2 landed2 = to_pose2(landed_world);
    const bool off = miss > 1e-6 || std::abs(wrap_angle(landed2.yaw - want.yaw)) > 1e-6;
    if (off && miss <= settings_.landing_tolerance && landed_world.translation().z() <= settings_.landing_tolerance) {
      I.plan.set_landing(i, landed2);
      footprints_[i].realized = landed2;
      footprints_[i].by_reach = true;
      refresh_overlap(i + 1);
      I.cog->notify_plan_changed();
      out_.footprints_changed = true;
    }
    if (same_pose(footprints_[i].realized, footprints_[i].given))
      footprints_[i].by_overlap = footprints_[i].by_reach = false;
    I.held_other = I.kin.swing_sole_in_support;
    I.swinging = -1;
    if (miss > settings_.landing_tolerance || landed_world.translation().z() > settings_.landing_tolerance) {
      I.failed = true;
      failure_ = "step " + std::to_string(i) + " (" + to_string(I.plan[i].side) + "): the swing sole stopped " +
                 std::to_string(miss) + " m from its landing position, " +
                 std::to_string(landed_world.translation().z()) + " m above the ground (blocked by the constraints)";
    } else {
      ++I.landed;
    }
  }
  // The row of a single support's first instant already belongs to its support foot.
  if (now.single() && !I.failed) switch_support(other(I.plan[now.step].side));
  if (now.kind == PhaseInfo::Kind::FinalDouble && tn >= I.plan.end_time() - 1e-9) {
    I.done = true;
    // Every phase boundary is a cycle (footstep_plan.hpp), so every step has touched down here;
    // should one not have, the walk must not end as if it had.
    if (!I.failed && I.landed != static_cast<int>(I.plan.size())) {
      I.failed = true;
      failure_ = "only " + std::to_string(I.landed) + " of " + std::to_string(I.plan.size()) +
                 " footsteps touched down before the end of the walk";
    }
  }

  out_.t = tn;
  out_.phase = now;
  out_.support = I.support;
  out_.double_support = !now.single();
  out_.q = I.q;
  out_.qdot = r.qdot;
  out_.waist = I.support_world * I.kin.waist_in_support;
  out_.sole[index(I.support)] = I.support_world;
  out_.sole[index(other(I.support))] = I.support_world * I.kin.swing_sole_in_support;
  out_.cog = I.cog->state().position;
  out_.zmp_ref = I.cog->state().zmp_ref;
  out_.zmp_plan = I.cog->state().zmp_plan;
  out_.waist_reference = waist_target;
  out_.relaxation = r.e;
  out_.waist_yaw_reference = w.yaw;
  out_.waist_yaw_relaxation = r.e_yaw;
  out_.qp_fallback_stage = r.fallback_stage;
  out_.swing_yaw_relaxation = r.e_swing_yaw;
  out_.qp_status = r.status;
  out_.min_distance = min_pair_distance(I.model, I.kin);
  const auto t6 = Clock::now();

  // ---- the in-process verdict of this row
  if (I.checks) I.checks->add(out_, I.plan);
  const auto t7 = Clock::now();
  out_.time_us.swing = elapsed_us(t0, t1) + elapsed_us(t2, t3);
  out_.time_us.cog = elapsed_us(t1, t2);
  out_.time_us.qp = elapsed_us(t3, t4);
  out_.time_us.landing = elapsed_us(t4c, t5);
  out_.time_us.kinematics = elapsed_us(t5, t6);
  out_.time_us.checks = I.checks ? elapsed_us(t6, t7) : 0.0;
  out_.time_us.total = elapsed_us(t0, t7) - elapsed_us(t4, t4c);
  return out_;
}

}  // namespace legmotion
