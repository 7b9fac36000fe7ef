// One control cycle of Fig. 2 (generator_cycle.hpp, docs/pipeline.md), shared by the pattern
// generator and the shadow of its landing look-ahead.
#include "legmotion/generator_cycle.hpp"

#include <cmath>

#include "legmotion/control/corrected_command.hpp"
#include "legmotion/geometry/pose2.hpp"
#include "legmotion/landing/landing_change_log.hpp"
#include "legmotion/landing/landing_modifier.hpp"
#include "legmotion/model/robot_model.hpp"
#include "legmotion/pattern_generator.hpp"

namespace legmotion {

namespace {

bool same_pose(const Pose2& a, const Pose2& b) {
  return std::abs(a.x - b.x) < 1e-9 && std::abs(a.y - b.y) < 1e-9 && std::abs(wrap_angle(a.yaw - b.yaw)) < 1e-9;
}

// A world reference (pose + twist) seen from the fixed support sole S.
TaskReference in_support(const Eigen::Isometry3d& S, const Eigen::Vector3d& p, double yaw, const Eigen::Vector3d& v,
                         double yaw_rate) {
  TaskReference r;
  const Eigen::Matrix3d Rt = S.linear().transpose();
  r.pose.linear() = Rt * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  r.pose.translation() = Rt * (p - S.translation());
  r.velocity.head<3>() = Rt * v;
  r.velocity.tail<3>() = Rt * Eigen::Vector3d(0.0, 0.0, yaw_rate);
  return r;
}

void log_change(CycleHooks* hooks, const CycleState& s, double t, double dt, std::size_t i, LandingCause cause,
                const Pose2& from, const Pose2& to) {
  if (hooks == nullptr || hooks->log == nullptr || same_pose(from, to)) return;
  hooks->log->record(t, dt, static_cast<int>(i), cause, from, to, s.plan.landing_time(i));
}

}  // namespace

void CycleState::assign(const CycleState& o) {
  plan = o.plan;  // vectors within their reserved capacity: no allocation
  swing = o.swing;
  cog->copy_state(*o.cog);
  kin = o.kin;  // same sizes: no allocation
  qp_in = o.qp_in;
  qp_in.kinematics = &kin;
  q = o.q;
  cycle = o.cycle;
  support = o.support;
  support_world = o.support_world;
  held_other = o.held_other;
  swing_velocity = o.swing_velocity;
  swing_velocity_valid = o.swing_velocity_valid;
  swinging = o.swinging;
  landed = o.landed;
  failed = o.failed;
  done = o.done;
}

bool refresh_overlap(const CycleContext& ctx, FootstepPlan& plan, std::size_t i, CycleHooks* hooks) {
  const GeneratorSettings& set = *ctx.settings;
  if (!set.landing_modification || i >= plan.size()) return false;
  const Footstep& st = plan[i];
  const Pose2 support = plan.foot_before_step(i, other(st.side));
  const OverlapResult r = resolve_overlap(support, st.pose, ctx.sole[index(other(st.side))], ctx.sole[index(st.side)],
                                          set.foot_margin, st.side);
  if (r.modified) plan.set_landing(i, r.landing);
  if (hooks != nullptr && hooks->footprints != nullptr) {
    RealizedFootstep& fp = (*hooks->footprints)[i];
    if (r.modified) fp.by_overlap = true;
    fp.realized = plan[i].pose;
  }
  return r.modified;
}

void switch_support(const CycleContext& ctx, CycleState& st, Side s) {
  if (s == st.support) return;
  st.support_world = st.support_world * st.kin.swing_sole_in_support;
  st.support = s;
  ctx.model->compute(st.q, st.support, st.kin);
  st.held_other = st.kin.swing_sole_in_support;
}

void run_cycle(const CycleContext& ctx, CycleState& s, LegQp& qp, CycleHooks* hooks, CycleTrace& trace) {
  using Clock = CycleTrace::Clock;
  const GeneratorSettings& set = *ctx.settings;
  const double dt = ctx.dt;
  trace.swing_started = false;
  trace.touched_down = -1;
  trace.stopped = false;
  if (s.done || s.failed) {
    trace.stopped = true;
    return;
  }
  std::vector<RealizedFootstep>* fps = hooks != nullptr ? hooks->footprints : nullptr;
  trace.t[0] = Clock::now();
  const double t = s.time(dt);
  const PhaseInfo mid = s.plan.phase_at(t + 0.5 * dt);

  // ---- support switch and swing start (Sec. IV): the first cycle of a single support
  if (mid.single() && s.swinging != mid.step) {
    if (s.swinging >= 0) {  // cannot happen with whole-period phases; never walk on past a missed landing
      s.failed = true;
      if (hooks != nullptr && hooks->failure != nullptr)
        *hooks->failure = "step " + std::to_string(s.swinging) +
                          " never touched down (its single support ended between cycles)";
      trace.stopped = true;
      return;
    }
    const Footstep& st = s.plan[mid.step];
    switch_support(ctx, s, other(st.side));
    const Pose2 before = s.plan[mid.step].pose;
    if (refresh_overlap(ctx, s.plan, mid.step, hooks))
      log_change(hooks, s, t + dt, dt, mid.step, LandingCause::Overlap, before, s.plan[mid.step].pose);
    const Pose2 support2 = to_pose2(s.support_world);
    const Pose2 start2 = to_pose2(s.support_world * s.kin.swing_sole_in_support);
    const double duration = std::round((s.plan.landing_time(mid.step) - t) / dt) * dt;
    s.swing.start(st.side, support2, start2, s.plan[mid.step].pose, duration, st.step_height);
    s.swinging = mid.step;
    trace.swing_started = true;
  }
  trace.t[1] = Clock::now();

  // ---- COG generator (Sec. II): waist reference
  s.cog->update();
  const WaistReference& w = s.cog->waist();
  trace.t[2] = Clock::now();

  // ---- swing-leg generator (Sec. IV) or the standing foot
  const bool single = mid.single();
  trace.single = single;
  TaskReference swing_ref;
  if (single) {
    const SwingReference& sr = s.swing.update();
    swing_ref = in_support(s.support_world, sr.position, sr.yaw, sr.velocity, sr.yaw_rate);
    trace.swing_reference = sr.position;
  } else {
    swing_ref.pose = s.held_other;
    swing_ref.velocity.setZero();
    trace.swing_reference = (s.support_world * s.held_other).translation();
  }
  Eigen::Vector3d waist_target = w.position;
  if (set.com_feedback > 0.0) {
    // The whole-body COM (from the kinematics of this cycle's start) follows the COG generator's
    // COG: the waist target moves by the horizontal COM error.
    const Eigen::Vector3d com_world = s.support_world * s.kin.com;
    waist_target.head<2>() += set.com_feedback * (s.cog->state().position - com_world).head<2>();
  }
  trace.waist_target = waist_target;
  trace.waist_yaw = w.yaw;
  s.qp_in.waist = in_support(s.support_world, waist_target, w.yaw, w.velocity, w.yaw_rate);
  trace.t[3] = Clock::now();

  // ---- constraint solver (Sec. III, Eq. 7-9)
  s.qp_in.kinematics = &s.kin;
  s.qp_in.q = s.q;
  s.qp_in.swing_sole = swing_ref;
  s.qp_in.swing_relaxed = single;
  s.qp_in.single_support_phase = single ? s.swing.phase() : 0.0;
  const LegQpResult* rp = &qp.solve(s.qp_in);
  // e of Eq. (9) against the reference as posed, for landing modification B: with the rate
  // limit below, b_xy - J_xy qdot of the unlimited required velocity b_xy (in the final approach
  // a sole the limit keeps from its landing in time is held back like one a constraint holds).
  Eigen::Vector2d e_reach = rp->e.head<2>();
  // Velocity-step limit of the swing sole (issue 13 item 3f). Where a constraint stops holding
  // the sole (a collision damper releasing it, the end of a reach limit), e falls to 0 and the
  // sole snaps back to its reference at the task gain K (half the pose error per cycle): a jump of
  // the commanded sole velocity. If the horizontal velocity J_xy qdot would change by more than
  // swing_velocity_step from the last cycle's, the x, y rows are solved once more with the
  // required velocity moved to within that step of the last velocity. Those rows carry the free
  // relaxation e_x, e_y, so the second problem has the same feasible joint velocities: every
  // damper (Eq. 2-6) holds as before, and where one forces a larger change, e takes it.
  trace.velocity_limited = false;
  // Not in the final approach (t_remain <= t_offset): there the sole must reach its landing by
  // touch-down, and a limited catch-up lands it short (measured: 7-11 mm on the deeply crossed
  // walks, or a step at touch-down where the held sole stops).
  const bool before_final_approach = single && s.swing.remaining() > s.swing.t_offset() + 1e-9;
  if (before_final_approach && set.swing_velocity_step > 0.0 && s.swing_velocity_valid &&
      rp->status == QpStatus::Ok) {
    const Eigen::Vector2d v = s.kin.swing_sole_jacobian.topRows<2>() * rp->qdot;
    const Eigen::Vector2d dv = v - s.swing_velocity;
    const Eigen::Vector2d b = v + rp->e.head<2>();  // the required velocity (J qdot + e = b)
    const double nb = (b - s.swing_velocity).norm();
    if (dv.norm() > set.swing_velocity_step && nb > set.swing_velocity_step) {
      // b_xy = v_ref + K (p_ref - p) becomes w, within the step of the last velocity: the
      // reference at the sole, velocity w.
      const Eigen::Vector2d w = s.swing_velocity + (b - s.swing_velocity) * (set.swing_velocity_step / nb);
      TaskReference& ref = s.qp_in.swing_sole;
      ref.velocity.head<2>() = w;
      ref.pose.translation().head<2>() = s.kin.swing_sole_in_support.translation().head<2>();
      const LegQpResult& r2 = qp.solve(s.qp_in);
      if (r2.status == QpStatus::Ok) trace.velocity_limited = true;
      e_reach = b - s.kin.swing_sole_jacobian.topRows<2>() * r2.qdot;
      rp = &r2;
    }
  }
  const LegQpResult& r = *rp;
  trace.result = &r;
  if (single && (r.status == QpStatus::Ok || r.status == QpStatus::RelaxedTasks)) {
    s.swing_velocity = s.kin.swing_sole_jacobian.topRows<2>() * r.qdot;
    s.swing_velocity_valid = true;
  } else {
    s.swing_velocity_valid = false;
  }
  s.q += r.qdot * dt;
  trace.t[4] = Clock::now();
  // The corrected command on this cycle's tasks, before landing modification B (timed apart).
  if (hooks != nullptr && hooks->command != nullptr) hooks->command->update(s.qp_in, s.support, s.support_world, !single);
  trace.t[5] = Clock::now();

  // ---- landing modification B (Eq. 10-11), then A again on the moved landing
  // Applied in the final approach of the swing (Algorithm 1's target has reached the landing):
  // earlier, e mostly measures transient detours around the support leg, which the stiff end
  // of the swing takes back, and must not move the footprint (docs/pipeline.md).
  if (single && set.landing_modification && s.swing.remaining() <= s.swing.t_offset() + 1e-9) {
    Eigen::Vector2d e = e_reach;
    for (int k = 0; k < 2; ++k) {
      const double a = std::abs(e[k]) - set.reach_deadband;
      e[k] = a > 0.0 ? std::copysign(a, e[k]) : 0.0;
    }
    // Bounded rate: e grows with the pose error (K x displacement), and a landing that jumps
    // ahead of the swing reference would make the reference chase it.
    const double en = e.norm();
    if (en > set.reach_speed_limit) e *= set.reach_speed_limit / en;
    if (e.squaredNorm() > 0.0) {
      const std::size_t i = static_cast<std::size_t>(s.swinging);
      const Pose2 before = s.plan[i].pose;
      const Pose2 moved = apply_relaxation_feedback(s.plan[i].pose, to_pose2(s.support_world).yaw, e, dt);
      const OverlapResult ov =
          resolve_overlap(to_pose2(s.support_world), moved, ctx.sole[index(other(s.plan[i].side))],
                          ctx.sole[index(s.plan[i].side)], set.foot_margin, s.plan[i].side);
      s.plan.set_landing(i, ov.landing);
      s.swing.correct_landing(ov.landing);
      if (fps != nullptr) {
        RealizedFootstep& fp = (*fps)[i];
        fp.by_reach = true;
        fp.by_overlap = fp.by_overlap || ov.modified;
        fp.realized = ov.landing;
      }
      log_change(hooks, s, t + dt, dt, i, LandingCause::Reach, before, ov.landing);
      const Pose2 next_before = i + 1 < s.plan.size() ? s.plan[i + 1].pose : Pose2{};
      if (refresh_overlap(ctx, s.plan, i + 1, hooks))
        log_change(hooks, s, t + dt, dt, i + 1, LandingCause::Overlap, next_before, s.plan[i + 1].pose);
      s.cog->notify_plan_changed();
      if (hooks != nullptr) hooks->footprints_changed = true;
    }
  }
  trace.t[6] = Clock::now();

  // ---- the new state: kinematics at q (reused by the next cycle), touch-down
  ++s.cycle;
  const double tn = s.time(dt);
  ctx.model->compute(s.q, s.support, s.kin);
  const PhaseInfo now = s.plan.phase_at(tn + 1e-7);
  if (single && !now.single()) {  // touch-down of the swing foot
    const std::size_t i = static_cast<std::size_t>(s.swinging);
    const Eigen::Isometry3d landed_world = s.support_world * s.kin.swing_sole_in_support;
    const Pose2 want = s.plan[i].pose;
    trace.touched_down = static_cast<int>(i);
    trace.commanded_landing = want;
    const double miss = std::hypot(landed_world.translation().x() - want.x, landed_world.translation().y() - want.y);
    if (fps != nullptr) {
      (*fps)[i].realized = want;
      (*fps)[i].landed = true;
    }
    // Within the tolerance, the footprint is where the sole stands: a sole held back by the
    // constraints at the very end (e below the reach dead band) lands up to about a millimetre
    // short, and the plan, the ZMP reference and the next step's overlap check follow the sole.
    const Pose2 landed2 = to_pose2(landed_world);
    const bool off = miss > 1e-6 || std::abs(wrap_angle(landed2.yaw - want.yaw)) > 1e-6;
    if (off && miss <= set.landing_tolerance && landed_world.translation().z() <= set.landing_tolerance) {
      s.plan.set_landing(i, landed2);
      log_change(hooks, s, tn, dt, i, LandingCause::Landed, want, landed2);
      if (fps != nullptr) {
        (*fps)[i].realized = landed2;
        (*fps)[i].by_reach = true;
      }
      const Pose2 next_before = i + 1 < s.plan.size() ? s.plan[i + 1].pose : Pose2{};
      if (refresh_overlap(ctx, s.plan, i + 1, hooks))
        log_change(hooks, s, tn, dt, i + 1, LandingCause::Overlap, next_before, s.plan[i + 1].pose);
      s.cog->notify_plan_changed();
      if (hooks != nullptr) hooks->footprints_changed = true;
    }
    if (fps != nullptr && same_pose((*fps)[i].realized, (*fps)[i].given))
      (*fps)[i].by_overlap = (*fps)[i].by_reach = (*fps)[i].by_prediction = false;
    s.held_other = s.kin.swing_sole_in_support;
    s.swinging = -1;
    if (miss > set.landing_tolerance || landed_world.translation().z() > set.landing_tolerance) {
      s.failed = true;
      if (hooks != nullptr && hooks->failure != nullptr)
        *hooks->failure = "step " + std::to_string(i) + " (" + to_string(s.plan[i].side) + "): the swing sole stopped " +
                          std::to_string(miss) + " m from its landing position, " +
                          std::to_string(landed_world.translation().z()) +
                          " m above the ground (blocked by the constraints)";
    } else {
      ++s.landed;
    }
  }
  // The row of a single support's first instant already belongs to its support foot.
  if (now.single() && !s.failed) switch_support(ctx, s, other(s.plan[now.step].side));
  if (now.kind == PhaseInfo::Kind::FinalDouble && tn >= s.plan.end_time() - 1e-9) {
    s.done = true;
    // Every phase boundary is a cycle (footstep_plan.hpp), so every step has touched down here;
    // should one not have, the walk must not end as if it had.
    if (!s.failed && s.landed != static_cast<int>(s.plan.size())) {
      s.failed = true;
      if (hooks != nullptr && hooks->failure != nullptr)
        *hooks->failure = "only " + std::to_string(s.landed) + " of " + std::to_string(s.plan.size()) +
                          " footsteps touched down before the end of the walk";
    }
  }
}

}  // namespace legmotion
