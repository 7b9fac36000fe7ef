#include "legmotion/control/stepper.hpp"

#include <algorithm>
#include <cmath>

#include "legmotion/geometry/pose2.hpp"
#include "legmotion/model/robot_models.hpp"
#include "legmotion/pattern_generator.hpp"
#include "legmotion/swing/swing_path.hpp"

namespace legmotion {

namespace {

void positive(double v, const char* field) {
  if (!std::isfinite(v) || v <= 0.0) throw InvalidArgument(field, "must be a positive finite number");
}
void nonneg(double v, const char* field) {
  if (!std::isfinite(v) || v < 0.0) throw InvalidArgument(field, "must be a non-negative finite number");
}

// World <-> stance frame (x forward, l toward the swing foot's own side).
struct StanceFrame {
  Eigen::Vector2d o, fx, fl;
  StanceFrame(const Pose2& stance, Side swing) : o(stance.x, stance.y) {
    fx << std::cos(stance.yaw), std::sin(stance.yaw);
    const Eigen::Vector2d fy(-fx.y(), fx.x());               // stance +y
    fl = swing == Side::Right ? Eigen::Vector2d(-fy) : fy;  // own side of the swing foot
  }
  Eigen::Vector2d local(const Eigen::Vector2d& p) const { return {fx.dot(p - o), fl.dot(p - o)}; }
  Eigen::Vector2d world(const Eigen::Vector2d& q) const { return o + q.x() * fx + q.y() * fl; }
};

}  // namespace

void StepperSettings::validate() const {
  positive(gravity, "gravity");
  nonneg(com_height, "com_height");
  nonneg(min_lateral, "min_lateral");
  nonneg(max_crossing, "max_crossing");
  positive(max_forward, "max_forward");
  positive(max_backward, "max_backward");
  positive(max_outward, "max_outward");
  if (max_outward <= min_lateral) throw InvalidArgument("max_outward", "must exceed min_lateral");
  nonneg(dead_band, "dead_band");
  nonneg(cop_margin, "cop_margin");
  positive(max_error_rate, "max_error_rate");
  nonneg(min_single_support, "min_single_support");
  positive(retime_rate, "retime_rate");
  positive(max_landing_speed, "max_landing_speed");
}

Stepper::Stepper(PatternGenerator& generator, const StepperSettings& settings)
    : gen_(generator), settings_(settings) {
  settings_.validate();
  if (settings_.com_height <= 0.0) settings_.com_height = generator.output().cog.z();
  positive(settings_.com_height, "com_height");
  omega_ = std::sqrt(settings_.gravity / settings_.com_height);
  dt_ = generator.settings().control_period;
  foot_margin_ = generator.settings().foot_margin;
  const RobotConfig& robot = generator.models()->config();
  for (Side s : {Side::Left, Side::Right}) sole_[index(s)] = ConvexPolygon::from_points(robot.sole_polygon_of(s));
  nominal_.resize(std::max<std::size_t>(generator.footprints().capacity(), 1));
}

bool Stepper::clamp_to_bounds(Side swing_side, const Pose2& stance, Eigen::Vector2d& p) const {
  const StanceFrame F(stance, swing_side);
  Eigen::Vector2d q = F.local(p);
  const double l_min = settings_.allow_crossing ? -settings_.max_crossing : settings_.min_lateral;
  const Eigen::Vector2d c(std::clamp(q.x(), -settings_.max_backward, settings_.max_forward),
                          std::clamp(q.y(), l_min, settings_.max_outward));
  if (c == q) return false;
  p = F.world(c);
  return true;
}

Eigen::Vector2d Stepper::beyond_cop_room(Side swing_side, const Pose2& stance, const Eigen::Vector2d& zmp_ref,
                                         const Eigen::Vector2d& e) const {
  const StanceFrame F(stance, swing_side);
  const Eigen::Vector2d z = F.local(zmp_ref);
  const Eigen::Vector2d el = F.local(F.o + e);  // e in the stance frame (a direction)
  const ConvexPolygon& P = sole_[index(other(swing_side))];
  const double ls = swing_side == Side::Right ? -1.0 : 1.0;  // l = ls * y of the stance sole
  double x_lo = 1e9, x_hi = -1e9, l_lo = 1e9, l_hi = -1e9;
  for (int k = 0; k < P.size(); ++k) {
    x_lo = std::min(x_lo, P.vertex(k).x());
    x_hi = std::max(x_hi, P.vertex(k).x());
    l_lo = std::min(l_lo, ls * P.vertex(k).y());
    l_hi = std::max(l_hi, ls * P.vertex(k).y());
  }
  const double m = settings_.cop_margin;
  auto excess = [m](double v, double lo, double hi) {
    const double room = std::max(0.0, v > 0.0 ? hi - m : -(lo + m));
    return v > 0.0 ? std::max(0.0, v - room) : std::min(0.0, v + room);
  };
  const Eigen::Vector2d ex(excess(el.x(), x_lo - z.x(), x_hi - z.x()), excess(el.y(), l_lo - z.y(), l_hi - z.y()));
  return ex.x() * F.fx + ex.y() * F.fl;
}

const StepperDecision& Stepper::update(const Eigen::Vector2d& dcm_error) {
  StepperDecision& d = decision_;
  d.retimed = d.clamped = d.moved_out_of_region = d.sent = d.frozen = false;
  d.timing_calls = 0;
  const FootstepPlan& plan = gen_.plan();
  // u_nom of footsteps added since the last cycle: as requested, before the stepper moves them.
  for (; known_ < plan.size() && known_ < nominal_.size(); ++known_) nominal_[known_] = gen_.footprints()[known_].given;

  const CycleOutput& out = gen_.output();
  const double t = gen_.time();
  // The error as the stepper uses it: at most max_error_rate dt from the last cycle's (a re-timed
  // or moved plan makes the reference's velocity, and so e, jump for a cycle).
  if (dcm_error.allFinite()) {
    const double lim = settings_.max_error_rate * dt_;
    const Eigen::Vector2d de = dcm_error - error_;
    error_ += de.norm() > lim ? Eigen::Vector2d(de * (lim / de.norm())) : de;
  }
  const PhaseInfo ph = plan.phase_at(t + 0.5 * dt_);
  if (!ph.single() || !error_.allFinite() || gen_.finished() ||
      static_cast<std::size_t>(ph.step) >= known_) {
    d.active = false;
    return d;
  }
  const std::size_t i = static_cast<std::size_t>(ph.step);
  const Footstep& st = plan[i];
  const Side swing = st.side;
  const Pose2 stance = to_pose2(out.sole[index(other(swing))]);
  if (step_ != ph.step) {  // a new swing: start from its nominal landing
    step_ = ph.step;
    commanded_ = plan[i].pose;
  }
  d.active = true;
  d.step = ph.step;
  d.nominal = nominal_[i];
  double T = plan.landing_time(i) - t;
  // Inside the freeze window the generator follows no change (it would report Frozen): the last
  // landing sent stands, and nothing is sent (the next swing starts from the error then).
  if (T <= gen_.settings().freeze_window_ratio * st.single_support + 1.5 * dt_) {
    d.frozen = true;
    d.remaining = T;
    d.predicted_error = beyond_cop_room(swing, stance, out.zmp_ref, error_) * std::exp(omega_ * T);
    return d;
  }

  // (1)-(2) with the CoP held at the edge of the stance sole (the stabilizer's DCM feedback has
  // this much room): only the part of e beyond that room diverges, e(T) - room = (e - room)
  // exp(omega T) per axis of the stance frame; inside the room the stabilizer captures alone.
  const Eigen::Vector2d e_room = beyond_cop_room(swing, stance, out.zmp_ref, error_);
  double growth = std::exp(omega_ * T);
  d.predicted_error = e_room * growth;
  Eigen::Vector2d u(d.nominal.x, d.nominal.y);
  if (d.predicted_error.norm() > settings_.dead_band) u += d.predicted_error;
  Eigen::Vector2d clamped = u;
  if (clamp_to_bounds(swing, stance, clamped)) {
    // (4) the largest T' <= T whose landing reaches the bounds: bisection on the scale exp(omega T').
    if (settings_.adapt_timing && d.predicted_error.norm() > settings_.dead_band) {
      const Eigen::Vector2d base(d.nominal.x, d.nominal.y);
      double lo = 1.0, hi = growth;  // scale exp(omega T'), T' in [0, T]
      Eigen::Vector2d probe = base + e_room * lo;
      // Out of bounds even for T' = 0 (the nominal landing itself, or an error beyond every
      // bound): no shorter swing brings it in, the timing stays and u is clamped.
      const bool reachable = !clamp_to_bounds(swing, stance, probe);
      if (reachable) {
        for (int it = 0; it < 40; ++it) {
          const double mid = 0.5 * (lo + hi);
          probe = base + e_room * mid;
          if (clamp_to_bounds(swing, stance, probe)) hi = mid; else lo = mid;
        }
      }
      // Bounds of the timing (Khadiv et al.'s T_min): the whole single support at least
      // min_single_support, and the time to go shrinks at most retime_rate dt per cycle beyond
      // the cycle's own dt (a step change of the plan makes the reference DCM jump).
      const double elapsed = t - plan.step_start(i);
      const double T_floor = std::max({settings_.min_single_support - elapsed, T - settings_.retime_rate * dt_, dt_});
      const double T_want = std::max(reachable ? std::log(lo) / omega_ : T, T_floor);
      if (T_want < T - 0.5 * dt_) {
        // The generator refuses below its freeze window + min_remaining_swing: try shorter first,
        // then longer, by periods, until it accepts (or the current time to go is reached).
        for (double Tc = T_want; Tc < T - 0.5 * dt_; Tc += dt_) {
          // change_timing on step i (change_remaining_swing refuses before the swing's first cycle)
          const ChangeStatus r = gen_.change_timing(i, t - plan.step_start(i) + Tc, plan[i].double_support);
          ++d.timing_calls;
          if (r == ChangeStatus::Applied) {
            d.retimed = true;
            T = plan.landing_time(i) - t;
            break;
          }
          if (r == ChangeStatus::Frozen || r == ChangeStatus::AlreadyLanded) break;
        }
        growth = std::exp(omega_ * T);
        d.predicted_error = e_room * growth;
        u = Eigen::Vector2d(d.nominal.x, d.nominal.y) + d.predicted_error;
      }
    }
    clamped = u;
    d.clamped = clamp_to_bounds(swing, stance, clamped);
    u = clamped;
  }
  // (5) a crossing landing (or one inside the forbidden region) goes fore or aft of the whole
  // forbidden region of the stance sole, so that neither it nor the way to it overlaps.
  const StanceFrame F(stance, swing);
  const ConvexPolygon region =
      forbidden_region(stance, d.nominal.yaw, sole_[index(other(swing))], sole_[index(swing)], foot_margin_);
  Eigen::Vector2d q = F.local(u);
  // With crossing forbidden the bounds keep l >= min_lateral; an overlap left there is landing
  // modification A's (it moves the landing outward).
  if (settings_.allow_crossing && (q.y() < 0.0 || region.contains(u))) {
    double front = -1e9, back = 1e9;
    for (int k = 0; k < region.size(); ++k) {
      const double x = F.local(region.vertex(k)).x();
      front = std::max(front, x);
      back = std::min(back, x);
    }
    const double clearance = 0.005;
    const double e_fwd = F.fx.dot(d.predicted_error);
    const bool go_front = std::abs(e_fwd) > 0.02 ? e_fwd > 0.0 : (front - q.x()) <= (q.x() - back);
    const double x = go_front ? std::max(q.x(), front + clearance) : std::min(q.x(), back - clearance);
    d.moved_out_of_region = x != q.x();
    q.x() = x;
    u = F.world(q);
  }
  // Rate limit of the commanded landing; a move whose straight way would cross the forbidden
  // region goes along the stance x axis first (out beyond the region), then sideways.
  const Eigen::Vector2d prev(commanded_.x, commanded_.y);
  const double max_move = settings_.max_landing_speed * dt_;
  Eigen::Vector2d next;
  if (region.segment_crosses_interior(prev, u)) {
    const Eigen::Vector2d p = F.local(prev);
    const double dx = std::clamp(q.x() - p.x(), -max_move, max_move);
    const double dl = std::abs(dx) < max_move ? std::clamp(q.y() - p.y(), -(max_move - std::abs(dx)), max_move - std::abs(dx)) : 0.0;
    next = F.world(Eigen::Vector2d(p.x() + dx, p.y() + dl));
    if (region.contains_strictly(next, 0.0)) next = F.world(Eigen::Vector2d(p.x() + dx, p.y()));
  } else {
    Eigen::Vector2d move = u - prev;
    if (move.norm() > max_move) move *= max_move / move.norm();
    next = prev + move;
  }
  const Eigen::Vector2d move = next - prev;
  const Pose2 landing{next.x(), next.y(), d.nominal.yaw};
  d.landing = landing;
  d.remaining = T;
  d.crossing = F.local(next).y() < 0.0;
  // A re-timing in this cycle may have moved the freeze window onto the present: nothing sent.
  if (d.retimed && T <= gen_.settings().freeze_window_ratio * plan[i].single_support + 1.5 * dt_) {
    d.frozen = true;
    return d;
  }
  if (move.squaredNorm() > 0.0) {
    const ChangeStatus r = gen_.change_footstep(i, landing);
    d.sent = true;
    d.landing_status = static_cast<int>(r);
    if (r == ChangeStatus::Applied) {
      commanded_ = landing;
      // (3) the later steps keep their shape around the new landing.
      if (settings_.shift_later_steps) {
        const Eigen::Vector2d shift(landing.x - d.nominal.x, landing.y - d.nominal.y);
        for (std::size_t j = i + 1; j < known_; ++j)
          gen_.change_footstep(j, Pose2{nominal_[j].x + shift.x(), nominal_[j].y + shift.y(), nominal_[j].yaw});
      }
    }
  }
  return d;
}

}  // namespace legmotion
