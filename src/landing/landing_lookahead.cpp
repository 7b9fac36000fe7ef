// Predictive landing correction: the generator's own cycle run ahead on a shadow state
// (landing_lookahead.hpp, docs/pipeline.md).
#include "legmotion/landing/landing_lookahead.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "legmotion/model/robot_model.hpp"
#include "legmotion/pattern_generator.hpp"

namespace legmotion {

namespace {

// Signed distance of the shadow's cart-table ZMP outside the support polygon of the cycle just
// run (the support sole, or both soles' hull in double support), allocation-free. Outside it is
// the largest edge distance (a lower bound of the Euclidean one, exact in sign); inside, minus
// the distance to the nearest edge.
double zmp_outside_support(const CycleContext& ctx, const CycleState& s, bool single) {
  Eigen::Vector2d pts[2 * ConvexPolygon::kMaxVertices];
  Eigen::Vector2d hull[2 * ConvexPolygon::kMaxVertices + 1];
  int n = 0;
  auto add = [&](Side side, const Eigen::Isometry3d& T) {
    const ConvexPolygon& poly = ctx.sole[index(side)];
    for (int i = 0; i < poly.size(); ++i)
      pts[n++] = (T * Eigen::Vector3d(poly.vertex(i).x(), poly.vertex(i).y(), 0.0)).head<2>();
  };
  add(s.support, s.support_world);
  if (!single) add(other(s.support), s.support_world * s.held_other);
  const int h = convex_hull(pts, n, hull);
  const Eigen::Vector2d p = s.cog->state().zmp_ref;
  if (h < 3) return std::numeric_limits<double>::infinity();
  double d = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < h; ++i) {
    const Eigen::Vector2d e = hull[(i + 1) % h] - hull[i];
    const Eigen::Vector2d nrm = Eigen::Vector2d(e.y(), -e.x()).normalized();  // outward (CCW)
    d = std::max(d, nrm.dot(p - hull[i]));
  }
  return d;
}

}  // namespace

LandingLookahead::LandingLookahead(const CycleContext& ctx, const CycleState& main, const LegQpSettings& qp_settings,
                                   std::size_t max_footsteps, int max_runs, double tolerance, int steps,
                                   bool lateral_only, bool adopt_always, double zmp_trigger)
    : ctx_(ctx),
      max_runs_(max_runs),
      tolerance_(tolerance),
      steps_(steps),
      lateral_only_(lateral_only),
      adopt_always_(adopt_always),
      zmp_trigger_(zmp_trigger) {
  shadow_.reset(new CycleState(ctx.sole[0], ctx.sole[1], main.swing.settings()));
  shadow_->plan = main.plan;
  shadow_->plan.reserve(max_footsteps);
  shadow_->cog.reset(new CogGenerator(*main.cog, &shadow_->plan));
  shadow_->kin.resize(ctx.model->n_spheres());
  qp_.reset(new LegQp(*ctx.model, qp_settings));
  shadow_->assign(main);
}

LandingLookahead::~LandingLookahead() = default;

void LandingLookahead::request(long cycle, bool from_requests) {
  if (!pending_) {
    requested_at_ = cycle;
    from_requests_ = false;
  }
  from_requests_ = from_requests_ || from_requests;
  pending_ = true;
}

void LandingLookahead::start_run(const CycleState& main, const std::vector<RealizedFootstep>* footprints) {
  CycleState& s = *shadow_;
  s.assign(main);
  n_targets_ = 0;
  run_outside_ = -std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(s.plan.size());
  const int j0 = s.swinging >= 0 ? s.swinging : s.landed;
  if (s.done || s.failed || j0 >= n) return;
  const int last = std::min(j0 + steps_ - 1, n - 1);
  // Run 1 starts from the requested landings (after landing modification A), not from what an
  // earlier job adopted: a prediction made from an older state must not stick.
  if (footprints != nullptr) {
    bool changed = false;
    for (int j = j0; j <= last; ++j) {
      const std::size_t u = static_cast<std::size_t>(j);
      const bool swinging = j == s.swinging;
      if (swinging && s.swing.frozen()) continue;
      s.plan.set_landing(u, (*footprints)[u].given);
      refresh_overlap(ctx_, s.plan, u, nullptr);
      if (swinging) s.swing.set_landing(s.plan[u].pose);
      changed = true;
    }
    if (changed) {
      refresh_overlap(ctx_, s.plan, static_cast<std::size_t>(last + 1), nullptr);
      s.cog->notify_plan_changed();
    }
  }
  for (int j = j0; j <= last; ++j) {
    Estimate& e = estimates_[n_targets_++];
    e.step = j;
    e.valid = false;
    e.start = s.plan[static_cast<std::size_t>(j)].pose;
    e.landing = e.ended = e.start;
  }
  cycles_left_ = static_cast<long>(std::llround((s.plan.landing_time(static_cast<std::size_t>(last)) - s.time(ctx_.dt)) /
                                                ctx_.dt)) + 2;
}

LandingLookahead::Status LandingLookahead::work(const CycleState& main, const std::vector<RealizedFootstep>& footprints,
                                                int budget, int& used) {
  used = 0;
  if (pending_) {
    pending_ = false;
    running_ = true;
    run_ = 1;
    residual_ = 0.0;
    previous_residual_ = std::numeric_limits<double>::infinity();
    converged_ = non_contracting_ = job_finished_ = triggered_ = balanced_ = false;
    start_run(main, from_requests_ ? &footprints : nullptr);
  }
  if (!running_) return Status::Idle;
  if (n_targets_ == 0) {  // nothing left to swing
    running_ = false;
    job_finished_ = true;
    converged_ = true;
    return Status::Idle;
  }
  CycleState& s = *shadow_;
  while (used < budget) {
    run_cycle(ctx_, s, *qp_, nullptr, trace_);
    ++used;
    --cycles_left_;
    if (!trace_.stopped) run_outside_ = std::max(run_outside_, zmp_outside_support(ctx_, s, trace_.single));
    if (trace_.touched_down >= 0) {
      for (int k = 0; k < n_targets_; ++k) {
        Estimate& e = estimates_[k];
        if (e.step != trace_.touched_down) continue;
        e.valid = true;
        e.ended = trace_.commanded_landing;
        Eigen::Vector2d d(e.ended.x - e.start.x, e.ended.y - e.start.y);
        if (lateral_only_) {  // along the lateral axis of the sole it landed beside
          const std::size_t j = static_cast<std::size_t>(e.step);
          const double yaw = s.plan.foot_before_step(j, other(s.plan[j].side)).yaw;
          const Eigen::Vector2d n(-std::sin(yaw), std::cos(yaw));
          d = d.dot(n) * n;
        }
        e.landing = Pose2{e.start.x + d.x(), e.start.y + d.y(), e.ended.yaw};
      }
    }
    if (estimates_[n_targets_ - 1].valid || s.failed || s.done || trace_.stopped || cycles_left_ <= 0) {
      zmp_outside_ = run_outside_;
      // The trigger: the first run is late correction alone; a shadow that stayed balanced (and
      // completed its steps) adopts nothing and ends the job (the walk stays the paper's).
      if (!adopt_always_ && !triggered_) {
        if (run_outside_ <= zmp_trigger_ && !s.failed) {
          balanced_ = true;
          for (int k = 0; k < n_targets_; ++k) estimates_[k].valid = false;
        } else {
          triggered_ = true;
        }
      }
      residual_ = 0.0;
      for (int k = 0; k < n_targets_; ++k) {
        const Estimate& e = estimates_[k];
        if (e.valid) residual_ = std::max(residual_, std::hypot(e.landing.x - e.start.x, e.landing.y - e.start.y));
      }
      return Status::RunCompleted;
    }
  }
  return Status::Running;
}

void LandingLookahead::next(const CycleState& main) {
  const bool contracting = run_ == 1 || residual_ < previous_residual_;
  if (residual_ < tolerance_) {
    converged_ = true;
  } else if (!contracting) {
    non_contracting_ = true;
  } else if (run_ < max_runs_) {
    previous_residual_ = residual_;
    ++run_;
    start_run(main, nullptr);
    return;
  }
  running_ = false;
  job_finished_ = true;
}

}  // namespace legmotion
