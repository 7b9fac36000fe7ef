// The walking stabilizer (stabilizer.hpp, docs/stabilizer.md).
#include "legmotion/control/stabilizer.hpp"

#include <algorithm>
#include <cmath>

#include "legmotion/geometry/pose2.hpp"
#include "legmotion/model/robot_model.hpp"
#include "legmotion/pattern_generator.hpp"

namespace legmotion {

namespace {

constexpr double kComplianceMinForce = 200.0;  // [N] the stance load above which the sag is used

double clamp(double v, double lim) { return std::max(-lim, std::min(lim, v)); }

// The point of `P` nearest to `p`, kept `margin` inside P's boundary (exact along an edge,
// approximate within `margin` of a corner).
Eigen::Vector2d project_inside(const ConvexPolygon& P, const Eigen::Vector2d& p, double margin) {
  if (P.signed_distance(p) <= -margin) return p;
  const int e = P.closest_edge(p);
  return P.closest_boundary_point(p) - margin * P.edge_normal(e);
}

// p projected into the convex hull of `pts` (n <= 64) shrunk by `margin`, allocation-free
// (Andrew's monotone chain into a stack array; the same edge rule as project_inside).
Eigen::Vector2d project_into_hull(Eigen::Vector2d* pts, int n, const Eigen::Vector2d& p, double margin) {
  std::sort(pts, pts + n, [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  Eigen::Vector2d H[130];
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross(H[k - 2], H[k - 1], pts[i]) <= 0.0) --k;
    H[k++] = pts[i];
  }
  for (int i = n - 2, t = k + 1; i >= 0; --i) {
    while (k >= t && cross(H[k - 2], H[k - 1], pts[i]) <= 0.0) --k;
    H[k++] = pts[i];
  }
  const int m = k - 1;  // CCW, H[m] == H[0]
  if (m < 3) return p;
  // signed distance: max over edges of the outward offset; closest edge point
  double best = -1e300;
  int be = 0;
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector2d d = H[i + 1] - H[i];
    const Eigen::Vector2d nrm = Eigen::Vector2d(d.y(), -d.x()).normalized();  // outward (CCW)
    const double off = (p - H[i]).dot(nrm);
    if (off > best) {
      best = off;
      be = i;
    }
  }
  bool inside = best <= -margin;
  if (inside) return p;
  // the nearest point of the boundary, then `margin` inward along that edge's normal
  double dmin = 1e300;
  Eigen::Vector2d q = p, nq = Eigen::Vector2d::Zero();
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector2d a = H[i], d = H[i + 1] - H[i];
    const double t = std::max(0.0, std::min(1.0, (p - a).dot(d) / d.squaredNorm()));
    const Eigen::Vector2d c = a + t * d;
    const double dist = (p - c).squaredNorm();
    if (dist < dmin) {
      dmin = dist;
      q = c;
      nq = Eigen::Vector2d(d.y(), -d.x()).normalized();
    }
  }
  (void)be;
  return q - margin * nq;
}

}  // namespace

void StabilizerSettings::validate() const {
  auto pos = [](double v, const char* f) {
    if (!std::isfinite(v) || v <= 0.0) throw InvalidArgument(f, "must be positive and finite");
  };
  auto nonneg = [](double v, const char* f) {
    if (!std::isfinite(v) || v < 0.0) throw InvalidArgument(f, "must be non-negative and finite");
  };
  pos(gravity, "gravity");
  nonneg(com_height, "com_height");
  nonneg(dcm_gain, "dcm_gain");
  nonneg(dcm_integral_gain, "dcm_integral_gain");
  pos(dcm_integral_time, "dcm_integral_time");
  nonneg(dcm_derivative_gain, "dcm_derivative_gain");
  pos(com_velocity_cutoff, "com_velocity_cutoff");
  nonneg(polygon_margin, "polygon_margin");
  pos(cop_damping, "cop_damping");
  pos(tilt_time_constant, "tilt_time_constant");
  pos(max_tilt, "max_tilt");
  if (max_tilt > 0.2) throw InvalidArgument("max_tilt", "must be at most 0.2 rad");
  nonneg(min_force, "min_force");
  pos(force_damping, "force_damping");
  pos(height_time_constant, "height_time_constant");
  pos(landing_damping, "landing_damping");
  nonneg(landing_dead_band, "landing_dead_band");
  pos(max_height, "max_height");
  if (max_height > 0.05) throw InvalidArgument("max_height", "must be at most 0.05 m");
  pos(air_time_constant, "air_time_constant");
  pos(max_height_rate, "max_height_rate");
  pos(sag_time_constant, "sag_time_constant");
  pos(max_landing_rate, "max_landing_rate");
  nonneg(landing_hold_height, "landing_hold_height");
  pos(reference_compliance, "reference_compliance");
  pos(compliance_time_constant, "compliance_time_constant");
  pos(min_gain_scale, "min_gain_scale");
  pos(max_gain_scale, "max_gain_scale");
  if (min_gain_scale > 1.0) throw InvalidArgument("min_gain_scale", "must be at most 1");
  if (max_gain_scale < 1.0) throw InvalidArgument("max_gain_scale", "must be at least 1");
}

Stabilizer::Stabilizer(const PatternGenerator& generator, const StabilizerSettings& settings)
    : generator_(generator), model_(generator.model()), settings_(settings), dt_(generator.settings().control_period) {
  settings_.validate();
  if (settings_.com_height <= 0.0) settings_.com_height = generator.output().cog.z();
  if (!(settings_.com_height > 0.0)) throw InvalidArgument("com_height", "must be positive");
  omega_ = std::sqrt(settings_.gravity / settings_.com_height);
  for (Side s : {Side::Left, Side::Right})
    sole_[index(s)] = ConvexPolygon::from_points(model_.config().sole_polygon_of(s));
  kin_.resize(model_.n_spheres());
  state_.compliance = settings_.reference_compliance;
}

Stabilizer::~Stabilizer() = default;

void Stabilizer::compute(const ControllerInput& in, GeneratorCorrections& out) {
  const StabilizerSettings& s = settings_;
  const CycleOutput& ref = *in.reference;
  const StateEstimate& est = *in.estimate;
  const Sensors& sen = *in.sensors;
  const double dt = dt_, w = omega_;

  // The cycle being commanded: the generator's next step. A double support ending at the next
  // time hands the frame to the other sole (the swinging step's side stands from then on).
  Side sup = ref.support;
  bool ds = ref.double_support;
  const PhaseInfo::Kind kind = ref.phase.kind;
  if (!ds && kind == PhaseInfo::Kind::Single && ref.t + dt >= ref.phase.t_end - 1e-9) {
    ds = true;  // the swinging sole lands: double support, the frame stays
  } else if (ds && kind != PhaseInfo::Kind::FinalDouble && ref.t + dt >= ref.phase.t_end - 1e-9) {
    const int next = kind == PhaseInfo::Kind::InitialDouble ? 0 : ref.phase.step + 1;
    const FootstepPlan& plan = generator_.plan();
    if (next >= 0 && static_cast<std::size_t>(next) < plan.size()) {
      sup = other(plan[static_cast<std::size_t>(next)].side);
      ds = false;
    }
  }
  const Side oth = other(sup);
  const int is = index(sup), io = index(oth);
  state_.support = sup;
  state_.double_support = ds;

  // ---- (1) COM and DCM from the encoders and the IMU, in the frame of the generator's sole.
  const Eigen::Isometry3d& S = ref.sole[index(ref.support)];
  const Eigen::Vector3d pS = S.translation();
  model_.compute(sen.q, ref.support, kin_);
  const Eigen::Vector3d r_kin = S.linear() * kin_.com;  // COM - p_S, as the kinematics see it
  const Eigen::Matrix3d R_kin = S.linear() * kin_.waist_in_support.linear();
  const Eigen::Matrix3d R_imu = est.base_orientation.toRotationMatrix();
  const Eigen::Matrix3d Rd = Eigen::Quaterniond::FromTwoVectors(R_kin.col(2), R_imu.col(2)).toRotationMatrix();
  const Eigen::Vector3d c_kin = pS + r_kin;
  kin_meas_swing_z_ = kin_.swing_sole_in_support.translation().z();
  const double meas_waist_z = kin_.waist_in_support.translation().z();
  model_.compute(in.command->q, ref.support, kin_);
  kin_cmd_swing_z_ = kin_.swing_sole_in_support.translation().z();
  const double leg_sag = kin_.waist_in_support.translation().z() - meas_waist_z;  // the stance leg's
  model_.compute(ref.q, ref.support, kin_);
  const Eigen::Vector3d c_ref = pS + S.linear() * kin_.com;
  if (!started_) {
    prev_kin_com_ = c_kin;
    prev_ref_com_ = c_ref;
  } else if (ref.support != prev_support_) {
    // The frame moved to the other sole: the measured kinematics anchored there differ by the
    // feet's own corrections and sag; no finite difference across the change.
    prev_kin_com_ = c_kin - kin_com_velocity_ * dt;
  }
  prev_support_ = ref.support;
  const double a = 1.0 - std::exp(-2.0 * M_PI * s.com_velocity_cutoff * dt);
  kin_com_velocity_ += a * ((c_kin - prev_kin_com_) / dt - kin_com_velocity_);
  const Eigen::Vector3d v_ref = (c_ref - prev_ref_com_) / dt;
  prev_kin_com_ = c_kin;
  prev_ref_com_ = c_ref;
  Eigen::Vector3d w_world = R_imu * est.base_angular_velocity;
  w_world.z() = 0.0;  // the generator's waist turns about z only: the rest is the robot rocking
  const Eigen::Vector3d c = pS + Rd * r_kin;
  const Eigen::Vector3d cd = Rd * kin_com_velocity_ + w_world.cross(c - pS);
  const Eigen::Vector2d e = (c + cd / w).head<2>() - (c_ref + v_ref / w).head<2>();
  if (!started_) {
    state_.dcm_average_error.setZero();
    started_ = true;
  }
  const double ai = dt / s.dcm_integral_time;
  state_.dcm_average_error += ai * (e - state_.dcm_average_error);
  // e' from the DCM dynamics xi' = omega (xi - p) of both the robot and the reference, with the
  // measured ZMP (lipm_walking_controller's dcmVelError), low-passed: no numerical derivative.
  const Eigen::Vector2d e_zmp = est.contacts.zmp - ref.zmp_ref;
  error_rate_ += a * (w * (e - e_zmp) - error_rate_);
  state_.com = c;
  state_.com_velocity = cd;
  state_.com_reference = c_ref;
  state_.dcm_error = e;

  // ---- (2) desired ZMP inside the support polygon of the commanded cycle
  Eigen::Vector2d pd = ref.zmp_ref;
  if (s.dcm_feedback)
    pd += (1.0 + s.dcm_gain / w) * e + (s.dcm_integral_gain / w) * state_.dcm_average_error +
          (s.dcm_derivative_gain / w) * error_rate_;
  ConvexPolygon foot[2];
  for (int i = 0; i < 2; ++i) foot[i] = sole_[i].transformed(to_pose2(ref.sole[i]));
  if (ds) {
    Eigen::Vector2d pts[2 * ConvexPolygon::kMaxVertices];
    int n = 0;
    for (int i = 0; i < 2; ++i)
      for (int k = 0; k < foot[i].size(); ++k) pts[n++] = foot[i].vertex(k);
    pd = project_into_hull(pts, n, pd, s.polygon_margin);
  } else {
    pd = project_inside(foot[is], pd, s.polygon_margin);
  }
  state_.desired_zmp = pd;

  // ---- (3) distribution over the feet
  const ContactEstimate& ce = est.contacts;
  const double F = std::max(0.0, ce.normal_force[0]) + std::max(0.0, ce.normal_force[1]);
  Eigen::Vector2d target_world[2] = {pd, pd};
  double alpha[2] = {0.0, 0.0};
  if (ds) {
    // Kajita 2010 Eq. 4-6: each foot aims at its point nearest to p_d, the load is shared by the
    // distances to those points (all on the foot containing p_d, linear across the gap).
    double dist[2];
    for (int i = 0; i < 2; ++i) {
      target_world[i] = project_inside(foot[i], pd, s.polygon_margin);
      dist[i] = (pd - target_world[i]).norm();
    }
    alpha[0] = dist[0] + dist[1] > 1e-9 ? dist[1] / (dist[0] + dist[1]) : 0.5;
    alpha[1] = 1.0 - alpha[0];
    if (!s.distribution) {  // no distribution: both feet aim at p_d and share the load evenly
      target_world[0] = target_world[1] = pd;
      alpha[0] = alpha[1] = 0.5;
    }
  } else {
    alpha[is] = 1.0;
    // a foot that touches before its landing (early touch-down): its CoP aims at its point
    // nearest to p_d, with no load asked of it
    target_world[io] = project_inside(foot[io], pd, s.polygon_margin);
  }
  for (int i = 0; i < 2; ++i) {
    const Eigen::Isometry3d& T = ref.sole[i];
    const Eigen::Vector2d d = target_world[i] - T.translation().head<2>();
    state_.cop_target[i] = T.linear().topLeftCorner<2, 2>().transpose() * d;
    state_.force_target[i] = alpha[i] * F;
  }

  // The admittance gains scaled to the measured compliance of the stance leg (a loop of
  // bandwidth K/D keeps its bandwidth when D follows K).
  const double g = s.compliance_scaling
                       ? std::max(s.min_gain_scale, std::min(s.max_gain_scale, s.reference_compliance /
                                                                                 std::max(state_.compliance, 1e-12)))
                       : 1.0;
  state_.gain_scale = g;
  const double D = g * s.cop_damping, Dz = g * s.force_damping, Dl = g * s.landing_damping;

  // ---- (4) foot damping: the ankle tilt from the CoP error, per foot on the ground
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector2d& th = state_.tilt[i];
    const double fz = ce.normal_force[i];
    // on the ground by the plan, or by the F/T sensor (an early touch-down)
    const bool on_ground = i == is || ds || (s.contact_damping && ce.contact[i]);
    if (s.foot_damping && on_ground && fz > s.min_force) {
      const Eigen::Vector2d dp = state_.cop_target[i] - ce.cop_in_sole[i];
      th.y() += dt * (fz * dp.x() / D - th.y() / s.tilt_time_constant);
      th.x() += dt * (-fz * dp.y() / D - th.x() / s.tilt_time_constant);
    } else {
      th -= th * std::min(1.0, dt / (on_ground ? s.tilt_time_constant : s.air_time_constant));
    }
    th.x() = clamp(th.x(), s.max_tilt);
    th.y() = clamp(th.y(), s.max_tilt);
  }

  // ---- (5) sole heights: force difference in double support, landing admittance and the
  // stance leg's sag in single support, every change at most max_height_rate
  double* h = state_.height;
  double target[2] = {h[0], h[1]};
  // every h_i returns to the height of the ground under its sole (0 but after an early
  // touch-down, below) with T_z
  for (int i = 0; i < 2; ++i)
    target[i] -= (target[i] - state_.ground_height[i]) * std::min(1.0, dt / s.height_time_constant);
  if (ds && s.force_difference) {
    const double err = (state_.force_target[io] - state_.force_target[is]) -
                       (ce.normal_force[io] - ce.normal_force[is]);
    const double u = -err / Dz;  // rate of h_o - h_s
    target[io] += dt * 0.5 * u;
    target[is] -= dt * 0.5 * u;
  }
  if (!ds) {
    // the other sole in the air aims at the sag the encoders show (h = sag), and yields to an
    // early contact (landing admittance)
    if (ref.support == sup && !ref.double_support) {
      const double sag = kin_cmd_swing_z_ - kin_meas_swing_z_;
      state_.sag += std::min(1.0, dt / s.sag_time_constant) * (sag - state_.sag);
      // the stance leg's compliance: the sag of the waist over its sole per newton of its load
      const double fs = ce.normal_force[is];
      if (fs > kComplianceMinForce)
        state_.compliance += std::min(1.0, dt / s.compliance_time_constant) * (leg_sag / fs - state_.compliance);
    }
    const double aim = s.sag_compensation ? state_.sag : 0.0;
    target[io] = h[io] + (aim - h[io]) * std::min(1.0, dt / s.air_time_constant);
    if (s.landing_admittance) {
      const double f = ce.normal_force[io] - s.landing_dead_band;
      if (f > 0.0) target[io] += dt * f / Dl;
    }
  }
  // Early touch-down (the F/T contact of the swinging sole before the planned landing): the sole
  // stays at the height where it touched while its reference still comes down (a bump, a sole
  // that swings low): h_o = z_touch - z_ref, rising at most max_landing_rate.
  const double z_ref = ref.swing_reference.z() - pS.z();
  double fast_rise = 0.0;
  if (!ds && s.landing_hold && ref.support == sup && !ref.double_support && ce.contact[io]) {
    if (!holding_) {
      holding_ = true;
      touch_height_ = z_ref + h[io];
      // a touch within landing_hold_height of the planned landing is the ordinary one (the
      // force difference control takes it); above it, the sole stays there
      hold_active_ = z_ref > s.landing_hold_height;
      // the sole stands there: the ground under it is that high (until it lifts off again)
      if (hold_active_ && s.touch_ground_height)
        state_.ground_height[io] = clamp(touch_height_, s.max_height);
    }
    const double hold = touch_height_ - z_ref;
    if (hold_active_ && hold > target[io]) {
      fast_rise = hold - target[io];
      target[io] = hold;
    }
  } else if (ds || !ce.contact[io]) {
    holding_ = false;
  }
  if (kind == PhaseInfo::Kind::Single && ref.phase.step != swing_step_) {
    swing_step_ = ref.phase.step;  // a swing starts: the ground under its landing is not known
    state_.ground_height[index(other(ref.support))] = 0.0;
  }
  const double step = s.max_height_rate * dt;
  for (int i = 0; i < 2; ++i) {
    double lim = step;
    if (i == io && fast_rise > 0.0) lim = std::max(step, s.max_landing_rate * dt);
    h[i] = clamp(h[i] + clamp(target[i] - h[i], lim), s.max_height);
  }

  // ---- corrections, relative to the commanded support sole
  out.waist_offset = Eigen::Vector3d(0.0, 0.0, -h[is]);
  out.other_sole_offset = Eigen::Vector3d(0.0, 0.0, h[io] - h[is]);
  out.support_tilt = state_.tilt[is];
  out.other_sole_tilt = state_.tilt[io];
}

}  // namespace legmotion
