// The checks of shared/tools/check_run.py, in-process (walk_checks.hpp). Each formula follows the
// checker's code line by line (same operations in the same order where it matters), so that the
// figures agree to rounding.
#include "legmotion/verdict/walk_checks.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <utility>

namespace legmotion {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRadToDeg = 180.0 / M_PI;  // CPython's math.degrees

// NaN-propagating extremes: a non-finite value wins, so a check on it fails.
inline void keep_max(double& best, double v) {
  if (!(v <= best)) best = v;
}
inline void keep_min(double& best, double v) {
  if (!(v >= best)) best = v;
}

// The rotation angle of R, |log3(R)| (accurate near 0 and pi).
double rotation_angle(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * w.norm(), 0.5 * (R.trace() - 1.0));
}

// Python's float repr (shortest round trip; exponent form below 1e-4 and from 1e16).
std::string py_repr(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0.0) return std::signbit(v) ? "-0.0" : "0.0";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::scientific);
  std::string s(buf, r.ptr);
  const std::size_t e = s.find('e');
  std::string mant = s.substr(0, e);
  const int exp = std::atoi(s.c_str() + e + 1);
  std::string sign;
  if (mant[0] == '-') {
    sign = "-";
    mant.erase(0, 1);
  }
  std::string digits;
  for (char c : mant)
    if (c != '.') digits += c;
  if (exp < -4 || exp >= 16) {
    std::string out = sign + digits.substr(0, 1);
    if (digits.size() > 1) out += "." + digits.substr(1);
    char eb[16];
    std::snprintf(eb, sizeof(eb), "e%c%02d", exp < 0 ? '-' : '+', std::abs(exp));
    return out + eb;
  }
  const int point = exp + 1;  // digits before the decimal point
  std::string out;
  if (point <= 0) {
    out = "0." + std::string(static_cast<std::size_t>(-point), '0') + digits;
  } else if (point >= static_cast<int>(digits.size())) {
    out = digits + std::string(static_cast<std::size_t>(point) - digits.size(), '0') + ".0";
  } else {
    out = digits.substr(0, static_cast<std::size_t>(point)) + "." + digits.substr(static_cast<std::size_t>(point));
  }
  return sign + out;
}

std::string format(const char* fmt, double v) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

// Python's float modulo (the result has the sign of the divisor).
double py_mod(double a, double b) {
  double m = std::fmod(a, b);
  if (m != 0.0 && ((m < 0.0) != (b < 0.0))) m += b;
  return m;
}

double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// check_run.py polygon_world: M.translation[:2] + M.rotation[:2, :2] @ v.
template <class Outline>
int polygon_world(const Outline& o, const Eigen::Isometry3d& M, Eigen::Vector2d* out) {
  for (int i = 0; i < o.n; ++i)
    out[i] = M.translation().head<2>() + M.linear().topLeftCorner<2, 2>() * o.v[static_cast<std::size_t>(i)];
  return o.n;
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

// check_run.py convex_hull: Andrew's monotone chain popping non-left turns (no tolerance), then
// lo[:-1] + hi[:-1]. `pts` (count <= kMaxHullPoints) is sorted in place; hull has room for count.
constexpr int kMaxHullPoints = 64;
int checker_hull(Eigen::Vector2d* pts, int count, Eigen::Vector2d* hull) {
  std::sort(pts, pts + count, [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return p[0] < q[0] || (p[0] == q[0] && p[1] < q[1]);
  });
  if (count < 3) {
    for (int i = 0; i < count; ++i) hull[i] = pts[i];
    return count;
  }
  Eigen::Vector2d lo[kMaxHullPoints], hi[kMaxHullPoints];
  int nl = 0, nh = 0;
  for (int i = 0; i < count; ++i) {
    while (nl >= 2 && cross(lo[nl - 2], lo[nl - 1], pts[i]) <= 0) --nl;
    lo[nl++] = pts[i];
  }
  for (int i = count - 1; i >= 0; --i) {
    while (nh >= 2 && cross(hi[nh - 2], hi[nh - 1], pts[i]) <= 0) --nh;
    hi[nh++] = pts[i];
  }
  int n = 0;
  for (int i = 0; i + 1 < nl; ++i) hull[n++] = lo[i];
  for (int i = 0; i + 1 < nh; ++i) hull[n++] = hi[i];
  return n;
}

// check_run.py signed_outside: > 0 the distance outside the CCW hull (largest edge distance).
double signed_outside(const Eigen::Vector2d& pt, const Eigen::Vector2d* hull, int n) {
  double worst = -1e9;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % n];
    const Eigen::Vector2d e = b - a;
    const Eigen::Vector2d nrm = Eigen::Vector2d(e[1], -e[0]) / (e.norm() + 1e-15);
    worst = std::max(worst, nrm.dot(pt - a));
  }
  return worst;
}

double seg_dist(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / (ab.dot(ab) + 1e-15), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// check_run.py polygons_gap: > 0 the gap, < 0 the SAT overlap depth.
double polygons_gap(const Eigen::Vector2d* P, int np_, const Eigen::Vector2d* Q, int nq) {
  double depth = kInf;
  for (int which = 0; which < 2; ++which) {
    const Eigen::Vector2d* poly = which == 0 ? P : Q;
    const int n = which == 0 ? np_ : nq;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d e = poly[(i + 1) % n] - poly[i];
      const Eigen::Vector2d ax = Eigen::Vector2d(-e[1], e[0]) / (e.norm() + 1e-15);
      double pmin = kInf, pmax = -kInf, qmin = kInf, qmax = -kInf;
      for (int k = 0; k < np_; ++k) {
        const double d = ax.dot(P[k]);
        pmin = std::min(pmin, d);
        pmax = std::max(pmax, d);
      }
      for (int k = 0; k < nq; ++k) {
        const double d = ax.dot(Q[k]);
        qmin = std::min(qmin, d);
        qmax = std::max(qmax, d);
      }
      const double sep = std::max(qmin - pmax, pmin - qmax);
      if (sep > 0) {
        double d = kInf;
        for (int k = 0; k < np_; ++k)
          for (int i2 = 0; i2 < nq; ++i2) d = std::min(d, seg_dist(P[k], Q[i2], Q[(i2 + 1) % nq]));
        for (int k = 0; k < nq; ++k)
          for (int i2 = 0; i2 < np_; ++i2) d = std::min(d, seg_dist(Q[k], P[i2], P[(i2 + 1) % np_]));
        return d;
      }
      depth = std::min(depth, -sep);
    }
  }
  return -depth;
}

// numpy.percentile(x, q) with the default linear interpolation (sorts x).
double percentile(std::vector<double>& x, double q) {
  if (x.empty()) return 0.0;
  std::sort(x.begin(), x.end());
  const double virt = (static_cast<double>(x.size()) - 1.0) * (q / 100.0);
  const double prev = std::floor(virt);
  const std::size_t i = static_cast<std::size_t>(prev);
  const std::size_t j = std::min(i + 1, x.size() - 1);
  const double g = virt - prev;
  const double a = x[i], b = x[j];
  const double d = b - a;
  return g >= 0.5 ? b - d * (1.0 - g) : a + d * g;  // numpy's _lerp
}

// Bits of WalkChecks::nonfinite_fields_ and the names they print as.
const char* const kFieldNames[] = {"t", "q", "waist", "lsole", "rsole", "cog", "zmp_ref", "zmp_plan",
                                   "min_distance", "zmp"};

}  // namespace

const char* to_string(SupportLabel s) {
  switch (s) {
    case SupportLabel::Left: return "left";
    case SupportLabel::Right: return "right";
    case SupportLabel::Double: return "double";
  }
  return "double";
}

SupportLabel support_label(const CycleOutput& out, const FootstepPlan& plan) {
  if (out.phase.kind != PhaseInfo::Kind::Single) return SupportLabel::Double;
  const Side stays = (out.phase.step >= 0 && static_cast<std::size_t>(out.phase.step) < plan.size())
                         ? other(plan[static_cast<std::size_t>(out.phase.step)].side)
                         : out.support;
  return stays == Side::Left ? SupportLabel::Left : SupportLabel::Right;
}

void CheckLimits::validate() const {
  auto positive = [](double v, const char* f) {
    if (!std::isfinite(v) || v <= 0.0) throw InvalidArgument(f, "must be a positive finite number");
  };
  auto non_negative = [](double v, const char* f) {
    if (!std::isfinite(v) || v < 0.0) throw InvalidArgument(f, "must be a non-negative finite number");
  };
  non_negative(joint_position, "joint_position");
  positive(joint_velocity_ratio, "joint_velocity_ratio");
  non_negative(distance_tolerance, "distance_tolerance");
  positive(slide, "slide");
  non_negative(slide_lever, "slide_lever");
  non_negative(ground, "ground");
  positive(landing_position, "landing_position");
  positive(landing_height, "landing_height");
  positive(landing_angle_deg, "landing_angle_deg");
  positive(kinematic_mismatch, "kinematic_mismatch");
  positive(zmp_error, "zmp_error");
  non_negative(zmp_support_margin, "zmp_support_margin");
  positive(gravity, "gravity");
  if (!std::isfinite(zmp_percentile) || zmp_percentile < 0.0 || zmp_percentile > 100.0)
    throw InvalidArgument("zmp_percentile", "must be between 0 and 100");
  if (zmp_edge_samples < 2 || zmp_edge_samples > 1000)
    throw InvalidArgument("zmp_edge_samples", "must be between 2 and 1000");
}

const CheckResult& WalkVerdict::check(const std::string& name) const {
  for (const auto& c : checks)
    if (c.name == name) return c;
  throw InvalidArgument("name", "no check named '" + name + "'");
}

WalkChecks::WalkChecks(const RobotConfig& robot, double control_period, double safety_distance,
                       const CheckLimits& limits, std::size_t max_rows, std::size_t max_landings)
    : WalkChecks(robot, std::make_shared<const WholeBodyModel>(robot), control_period, safety_distance, limits,
                 max_rows, max_landings) {}

WalkChecks::WalkChecks(const RobotConfig& robot, std::shared_ptr<const WholeBodyModel> model,
                       double control_period, double safety_distance, const CheckLimits& limits,
                       std::size_t max_rows, std::size_t max_landings)
    : model_(std::move(model)), limits_(limits), dt_(control_period), safety_distance_(safety_distance) {
  if (!model_) throw InvalidArgument("model", "is null");
  limits_.validate();
  if (!std::isfinite(control_period) || control_period <= 0.0)
    throw InvalidArgument("control_period", "must be a positive finite number");
  if (!std::isfinite(safety_distance) || safety_distance < 0.0)
    throw InvalidArgument("safety_distance", "must be a non-negative finite number");
  for (int s = 0; s < 2; ++s) {
    const auto& poly = robot.sole_polygon_of(static_cast<Side>(s));  // check_run.py: sole_polygons or sole_polygon
    if (poly.size() < 3 || poly.size() > static_cast<std::size_t>(kMaxVertices))
      throw InvalidArgument(robot.sole_polygon_field(static_cast<Side>(s)), "must have 3 to 32 vertices");
    outline_[s].n = static_cast<int>(poly.size());
    for (std::size_t i = 0; i < poly.size(); ++i) outline_[s].v[i] = poly[i];
  }
  mass_ = model_->total_mass();
  frames_.resize(model_->n_spheres());
  pairs_.clear();
  for (const auto& p : robot.collision_pairs) {
    int a = -1, b = -1;
    for (std::size_t i = 0; i < robot.collision_spheres.size(); ++i) {
      if (robot.collision_spheres[i].name == p.first) a = static_cast<int>(i);
      if (robot.collision_spheres[i].name == p.second) b = static_cast<int>(i);
    }
    if (a < 0 || b < 0) throw InvalidArgument("collision_pairs", "'" + p.first + "', '" + p.second + "': no such sphere");
    pairs_.push_back({a, b, robot.collision_spheres[static_cast<std::size_t>(a)].radius,
                      robot.collision_spheres[static_cast<std::size_t>(b)].radius});
  }
  landings_.reserve(max_landings);
  reserve(max_rows);
  clear();
}

WalkChecks::~WalkChecks() = default;
WalkChecks::WalkChecks(WalkChecks&&) noexcept = default;
WalkChecks& WalkChecks::operator=(WalkChecks&&) noexcept = default;

void WalkChecks::reserve(std::size_t rows) {
  const Eigen::Index want = static_cast<Eigen::Index>(std::max<std::size_t>(rows, 8));
  if (zmp_.rows() >= want) return;
  zmp_.conservativeResize(want, Eigen::NoChange);
  zmp_error_.conservativeResize(want);
  zmp_outside_.conservativeResize(want);
}

void WalkChecks::clear() {
  n_ = 0;
  landings_.clear();
  last_ = CycleChecks();
  anchored_[0] = anchored_[1] = false;
  slide_ = 0.0;
  min_distance_ = kInf;
  min_distance_t_ = 0.0;
  lowest_ = kInf;
  joint_violation_ = 0.0;
  velocity_ratio_ = 0.0;
  kin_mismatch_ = 0.0;
  nonfinite_fields_ = 0;
}

Eigen::Vector2d WalkChecks::zmp_of_row(std::size_t row, std::size_t last) const {
  // Samples j = 0 .. len-1 are rows 1 .. last (those with a central velocity).
  const long len = static_cast<long>(last);
  const long j = static_cast<long>(row) - 1;
  const double dt = dt_;
  auto c = [&](long i) -> const Eigen::Vector3d& { return ring(static_cast<std::size_t>(i + 1)).com; };
  auto L = [&](long i) -> const Eigen::Vector3d& { return ring(static_cast<std::size_t>(i + 1)).ang; };
  if (len < 2) return c(j).head<2>();
  // numpy.gradient at sample i of f (uniform spacing dt, first-order ends).
  auto grad = [&](auto&& f, long i) -> Eigen::Vector3d {
    if (i == 0) return (f(1) - f(0)) / dt;
    if (i == len - 1) return (f(len - 1) - f(len - 2)) / dt;
    return (f(i + 1) - f(i - 1)) / (2. * dt);
  };
  auto g = [&](long i) -> Eigen::Vector3d { return grad(c, i); };
  const Eigen::Vector3d a = grad(g, j);
  const Eigen::Vector3d ld = grad(L, j);
  const Eigen::Vector3d& cj = c(j);
  const double m = mass_;
  const double den = m * (limits_.gravity + a[2]);
  return Eigen::Vector2d(cj[0] - (m * cj[2] * a[0] + ld[1]) / den, cj[1] - (m * cj[2] * a[1] - ld[0]) / den);
}

double WalkChecks::outside_support(std::size_t row, const Eigen::Vector2d& p) const {
  const RowState& s = ring(row);
  static_assert(2 * kMaxVertices <= kMaxHullPoints, "room for both soles' outlines");
  Eigen::Vector2d pts[2 * kMaxVertices];
  Eigen::Vector2d hull[2 * kMaxVertices];
  int n = 0;
  for (int side = 0; side < 2; ++side) {
    if (s.support == static_cast<SupportLabel>(side) || s.support == SupportLabel::Double)
      n += polygon_world(outline_[side], s.sole[side], pts + n);
  }
  const int h = checker_hull(pts, n, hull);
  return signed_outside(p, hull, h);
}

void WalkChecks::add(const CycleOutput& out, SupportLabel support) {
  const std::size_t r = n_;
  if (static_cast<Eigen::Index>(r) >= zmp_.rows()) reserve(2 * static_cast<std::size_t>(zmp_.rows()));
  RowState& s = ring(r);
  s.waist = out.waist;
  s.q = out.q;
  s.support = support;
  s.zmp_ref = out.zmp_ref;
  s.com.setZero();
  s.ang.setZero();
  model_->frames(out.waist, out.q, frames_);
  s.sole[0] = frames_.sole[0];
  s.sole[1] = frames_.sole[1];

  CycleChecks& c = last_;
  c = CycleChecks();
  c.row = static_cast<int>(r);
  c.t = out.t;
  c.support = support;

  // ---- finite values (check_run.py: every numeric column)
  unsigned bad = 0;
  if (!std::isfinite(out.t)) bad |= 1u << 0;
  if (!out.q.allFinite()) bad |= 1u << 1;
  if (!out.waist.matrix().allFinite()) bad |= 1u << 2;
  if (!out.sole[0].matrix().allFinite()) bad |= 1u << 3;
  if (!out.sole[1].matrix().allFinite()) bad |= 1u << 4;
  if (!out.cog.allFinite()) bad |= 1u << 5;
  if (!out.zmp_ref.allFinite()) bad |= 1u << 6;
  if (!out.zmp_plan.allFinite()) bad |= 1u << 7;
  if (!std::isfinite(out.min_distance)) bad |= 1u << 8;
  nonfinite_fields_ |= bad;

  // ---- joint position and velocity limits (finite differences of q)
  const Vector12& lo = model_->lower_limits();
  const Vector12& hi = model_->upper_limits();
  const Vector12& vmax = model_->velocity_limits();
  double viol = 0.0;
  for (int k = 0; k < kLegDofs; ++k) {
    keep_max(viol, lo[k] - out.q[k]);
    keep_max(viol, out.q[k] - hi[k]);
  }
  c.joint_limit_violation = viol;
  keep_max(joint_violation_, viol);
  if (r >= 1) {
    const Vector12& qp = ring(r - 1).q;
    double ratio = 0.0;
    for (int k = 0; k < kLegDofs; ++k) keep_max(ratio, std::abs((out.q[k] - qp[k]) / dt_) / vmax[k]);
    c.velocity_ratio = ratio;
    keep_max(velocity_ratio_, ratio);
  }

  // ---- reported sole poses against forward kinematics
  double kin = 0.0;
  for (int side = 0; side < 2; ++side) {
    const Eigen::Isometry3d& M = frames_.sole[side];
    const Eigen::Isometry3d& C = out.sole[side];
    keep_max(kin, (M.translation() - C.translation()).norm());
    keep_max(kin, rotation_angle(M.linear().transpose() * C.linear()) * 0.1);
  }
  c.kinematic_mismatch = kin;
  keep_max(kin_mismatch_, kin);

  // ---- legs apart: sphere pairs
  double dmin = kInf;
  for (const auto& p : pairs_) {
    const double d = (frames_.sphere_centers.col(p.a) - frames_.sphere_centers.col(p.b)).norm() - p.ra - p.rb;
    keep_min(dmin, d);
  }
  c.min_distance = dmin;
  if (dmin < min_distance_ || (std::isnan(dmin) && !std::isnan(min_distance_))) {
    min_distance_ = dmin;
    min_distance_t_ = out.t;
  }

  // ---- every sole corner above the ground
  double lowest = kInf;
  for (int side = 0; side < 2; ++side) {
    const Eigen::Isometry3d& M = frames_.sole[side];
    for (int i = 0; i < outline_[side].n; ++i) {
      const Eigen::Vector2d& v = outline_[side].v[static_cast<std::size_t>(i)];
      keep_min(lowest, (M * Eigen::Vector3d(v[0], v[1], 0.0)).z());
    }
  }
  c.lowest_corner = lowest;
  keep_min(lowest_, lowest);

  // ---- standing soles do not slide or turn (anchored at the first row they stand)
  for (int side = 0; side < 2; ++side) {
    const bool standing = support == static_cast<SupportLabel>(side) || support == SupportLabel::Double;
    if (!standing) {
      anchored_[side] = false;
      continue;
    }
    if (!anchored_[side]) {
      anchor_[side] = frames_.sole[side];
      anchored_[side] = true;
    }
    const Eigen::Isometry3d rel = anchor_[side].inverse() * frames_.sole[side];
    keep_max(slide_, rel.translation().norm());
    keep_max(slide_, limits_.slide_lever * rotation_angle(rel.linear()));
  }
  c.slide = slide_;

  // ---- touch-down: a single support followed by a double support
  if (r >= 1 && support == SupportLabel::Double && ring(r - 1).support != SupportLabel::Double) {
    Landing l;
    l.row = static_cast<int>(r);
    l.t = out.t;
    l.swing = ring(r - 1).support == SupportLabel::Left ? Side::Right : Side::Left;
    l.sole[0] = frames_.sole[0];
    l.sole[1] = frames_.sole[1];
    landings_.push_back(l);
    c.landed = true;
  }

  // ---- multi-body ZMP: centroidal momentum of row r-1 (central velocity), then the ZMP of the
  // rows the new sample changes: r-3 final, r-2 and r-1 with numpy.gradient's end formulas.
  n_ = r + 1;
  if (r >= 2) {
    const RowState& a = ring(r - 2);
    const RowState& b = ring(r);
    RowState& m = ring(r - 1);
    const Vector18 v = model_->velocity_between(a.waist, a.q, b.waist, b.q, 2 * dt_);
    const CentroidalMomentum h = model_->centroidal_momentum(m.waist, m.q, v);
    m.com = h.com;
    m.ang = h.angular;
    const std::size_t last = r - 1;
    for (std::size_t k = (r >= 4 ? r - 3 : 1); k <= last; ++k) {
      zmp_.row(static_cast<Eigen::Index>(k)) = zmp_of_row(k, last).transpose();
      const Eigen::Vector2d p = zmp_.row(static_cast<Eigen::Index>(k)).transpose();
      zmp_error_[static_cast<Eigen::Index>(k)] = (p - ring(k).zmp_ref).norm();
      zmp_outside_[static_cast<Eigen::Index>(k)] = k + 3 <= r ? outside_support(k, p) : 0.0;
    }
    zmp_.row(0) = zmp_.row(1);
    zmp_.row(static_cast<Eigen::Index>(r)) = zmp_.row(static_cast<Eigen::Index>(last));
    if (r >= 4) {
      const std::size_t k = r - 3;
      c.zmp_row = static_cast<int>(k);
      c.zmp = zmp_.row(static_cast<Eigen::Index>(k)).transpose();
      c.zmp_error = zmp_error_[static_cast<Eigen::Index>(k)];
      c.zmp_outside = zmp_outside_[static_cast<Eigen::Index>(k)];
    }
  } else {
    // No central velocity yet: the COM's ground projection (a motion at rest).
    const Eigen::Vector3d com = model_->com(out.waist, out.q);
    for (std::size_t k = 0; k <= r; ++k) zmp_.row(static_cast<Eigen::Index>(k)) = com.head<2>().transpose();
  }
}

WalkVerdict WalkChecks::verdict(const std::vector<RealizedFootstep>& footprints, const std::string& stop_reason) const {
  return verdict(footprints, stop_reason, limits_);
}

WalkVerdict WalkChecks::verdict(const std::vector<RealizedFootstep>& footprints, const std::string& stop_reason,
                                const CheckLimits& L) const {
  L.validate();
  WalkVerdict V;
  V.completed = stop_reason.empty();
  std::vector<std::string> fails;  // check_run.py's FAIL lines, in its order
  auto add = [&](const char* name, double value, double limit, bool passed, bool enforced, const std::string& msg) {
    CheckResult r;
    r.name = name;
    r.value = value;
    r.limit = limit;
    r.passed = passed;
    r.enforced = enforced;
    if (!passed) r.message = msg;
    if (!passed && enforced) fails.push_back(msg);
    V.checks.push_back(r);
  };
  const bool expect = L.expect_collision;
  const double ds = safety_distance_;

  {
    // The multi-body ZMP (revised as rows arrive) is checked here, over every row. The value is
    // the number of quantities (trajectory.csv column groups) with a non-finite value.
    unsigned fields = nonfinite_fields_;
    if (!zmp().allFinite()) fields |= 1u << 9;
    int kinds = 0;
    for (int b = 0; b < 10; ++b) kinds += (fields >> b) & 1u;
    std::string names = "[";
    for (int b = 0; b < 10; ++b)
      if (fields & (1u << b)) names += std::string(names.size() > 1 ? ", '" : "'") + kFieldNames[b] + "'";
    names += "]";
    add("finite", kinds, 0.0, kinds == 0, true, "non-finite values in " + names);
  }
  add("joint_limit_violation_rad", joint_violation_, L.joint_position, joint_violation_ <= L.joint_position, true,
      format("joint limits violated by %.2e rad", joint_violation_));
  add("max_joint_velocity_ratio", velocity_ratio_, L.joint_velocity_ratio, velocity_ratio_ <= L.joint_velocity_ratio,
      true, format("joint velocity ratio %.3f > 1", velocity_ratio_));
  add("kinematic_mismatch", kin_mismatch_, L.kinematic_mismatch, kin_mismatch_ < L.kinematic_mismatch, true,
      format("CSV sole poses differ from FK of the URDF by %.2e", kin_mismatch_));
  V.min_distance_time = min_distance_t_;
  if (expect) {
    add("min_distance", min_distance_, ds, min_distance_ < ds, true,
        format("baseline expected to violate d_s but min distance %.4f >= ", min_distance_) + py_repr(ds));
  } else {
    add("min_distance", min_distance_, ds - L.distance_tolerance, min_distance_ >= ds - L.distance_tolerance, true,
        format("legs came to %.4f m < d_s ", min_distance_) + py_repr(ds) + " m (t=" + py_repr(min_distance_t_) + ")");
  }
  add("support_slide", slide_, L.slide, slide_ < L.slide, true,
      format("a standing sole slid or turned by %.3f mm (rotation counted as 0.1 m x rad)", slide_ * 1000));
  add("lowest_sole_corner", lowest_, -L.ground, lowest_ > -L.ground, true,
      format("a sole corner went %.2f mm below the ground", -lowest_ * 1000));

  // ---- landings, zipped with the footprints as check_run.py does
  const std::size_t nl = landings_.size(), nf = footprints.size();
  add("landings", static_cast<double>(nl), static_cast<double>(nf), nl == nf, true,
      std::to_string(nl) + " landings in trajectory vs " + std::to_string(nf) + " footprints");
  int side_bad = 0, modified_bad = 0;
  double z_max = 0.0, tilt_max = 0.0, yaw_max = 0.0, land_err = 0.0, min_gap = kInf;
  std::string side_msg, z_msg, tilt_msg, modified_msg, yaw_msg;
  for (std::size_t i = 0; i < std::min(nl, nf); ++i) {
    const Landing& l = landings_[i];
    const RealizedFootstep& fp = footprints[i];
    const std::string step = "step " + std::to_string(fp.step);
    // As python/legmotion/run.py writes footprints.json: realized equal to given (to 1e-9 m,
    // 1e-7 deg) is written as given, with no reason.
    const double gyaw = fp.given.yaw * kRadToDeg;
    double rx = fp.realized.x, ry = fp.realized.y, ryaw = fp.realized.yaw * kRadToDeg;
    const bool same = std::abs(fp.given.x - rx) <= 1e-9 && std::abs(fp.given.y - ry) <= 1e-9 &&
                      std::abs(py_mod(gyaw - ryaw + 180.0, 360.0) - 180.0) <= 1e-7;
    std::string reasons = "[]";
    bool has_reason = false;
    if (same) {
      rx = fp.given.x;
      ry = fp.given.y;
      ryaw = gyaw;
    } else if (fp.by_overlap || fp.by_reach) {
      has_reason = true;
      reasons = fp.by_overlap && fp.by_reach ? "['overlap', 'reach']" : fp.by_overlap ? "['overlap']" : "['reach']";
    }
    const Eigen::Isometry3d& M = l.sole[index(l.swing)];
    if (fp.side != l.swing) {
      const std::string msg = step + " side " + to_string(fp.side) + " but " + to_string(l.swing) + " landed";
      if (side_bad++ == 0) side_msg = msg;
      fails.push_back(msg);
    }
    const double e = std::hypot(M.translation().x() - rx, M.translation().y() - ry);
    const double eyaw = std::abs(py_mod(yaw_of(M.linear()) * kRadToDeg - ryaw + 180.0, 360.0) - 180.0);
    keep_max(land_err, e);
    const double z = M.translation().z();
    keep_max(z_max, std::abs(z));
    if (!(std::abs(z) < L.landing_height)) {
      const std::string msg = step + format(" landed at z=%.4f", z);
      if (z_msg.empty()) z_msg = msg;
      fails.push_back(msg);
    }
    const double tilt = std::acos(std::max(-1.0, std::min(1.0, M.linear()(2, 2)))) * kRadToDeg;
    keep_max(tilt_max, tilt);
    if (!(tilt < L.landing_angle_deg)) {
      const std::string msg = step + format(" landed tilted by %.2f deg", tilt);
      if (tilt_msg.empty()) tilt_msg = msg;
      fails.push_back(msg);
    }
    const bool moved = std::hypot(fp.given.x - rx, fp.given.y - ry) > 1e-6 || std::abs(gyaw - ryaw) > 1e-4;
    if (moved != has_reason) {
      const std::string msg = step + ": realized " + (moved ? "differs from" : "equals") +
                              " given but modified_by=" + reasons;
      if (modified_bad++ == 0) modified_msg = msg;
      fails.push_back(msg);
    }
    keep_max(yaw_max, eyaw);
    if (!(eyaw < L.landing_angle_deg)) {
      const std::string msg = step + format(" yaw off by %.2f deg", eyaw);
      if (yaw_msg.empty()) yaw_msg = msg;
      fails.push_back(msg);
    }
    // Footprint overlap with the stance foot at the landing.
    Eigen::Vector2d P[kMaxVertices], Q[kMaxVertices];
    const int sw = index(l.swing), ot = index(other(l.swing));
    const int np_ = polygon_world(outline_[sw], l.sole[sw], P);
    const int nq = polygon_world(outline_[ot], l.sole[ot], Q);
    min_gap = std::min(min_gap, polygons_gap(P, np_, Q, nq));
  }
  // The per-landing checks, one entry each (their FAIL lines were queued landing by landing).
  auto listed = [&](const char* name, double value, double limit, bool passed, const std::string& msg) {
    CheckResult r;
    r.name = name;
    r.value = value;
    r.limit = limit;
    r.passed = passed;
    r.message = passed ? "" : msg;
    V.checks.push_back(r);
  };
  listed("landing_side", side_bad, 0, side_bad == 0, side_msg);
  listed("landing_height", z_max, L.landing_height, z_msg.empty(), z_msg);
  listed("landing_tilt_deg", tilt_max, L.landing_angle_deg, tilt_msg.empty(), tilt_msg);
  listed("modified_by", modified_bad, 0, modified_bad == 0, modified_msg);
  listed("landing_yaw_deg", yaw_max, L.landing_angle_deg, yaw_msg.empty(), yaw_msg);
  add("landing_error", land_err, L.landing_position, land_err < L.landing_position, true,
      format("a sole landed %.2f mm from its realized footprint", land_err * 1000));
  add("min_sole_gap", min_gap, 0.0, min_gap > 0.0, !expect, format("realized footprints overlap (gap %.4f m)", min_gap));

  // ---- multi-body ZMP over rows 1 + e .. n - 2 - e
  const long n = static_cast<long>(n_);
  const long first = 1 + L.zmp_edge_samples, end = n - 1 - L.zmp_edge_samples;  // [first, end)
  std::vector<double> err;
  double outside = 0.0, err_max = 0.0;
  for (long k = first; k < end; ++k) {
    err.push_back(zmp_error_[k]);
    keep_max(err_max, zmp_error_[k]);
    keep_max(outside, zmp_outside_[k]);
  }
  V.zmp_samples = static_cast<int>(err.size());
  V.zmp_error_max = err_max;
  double p = percentile(err, L.zmp_percentile);
  for (double x : err)
    if (std::isnan(x)) p = x;
  add("multibody_zmp_vs_ref_p995", p, L.zmp_error, p <= L.zmp_error, !expect,
      format("multi-body ZMP off the reference by %.1f cm (99.5th percentile)", p * 100));
  add("zmp_outside_support_max", outside, L.zmp_support_margin, outside <= L.zmp_support_margin, !expect,
      format("ZMP leaves the support polygon by %.1f cm", outside * 100));

  V.expectation_met = V.completed && fails.empty();
  V.success = V.expectation_met && !expect;
  if (!V.completed) {
    V.failure = stop_reason;
  } else if (!fails.empty()) {
    V.failure = fails.front();
  } else if (expect) {
    V.failure = format("legs came to %.4f m < d_s ", min_distance_) + py_repr(ds) + " m (t=" +
                py_repr(min_distance_t_) + ")";
  }
  return V;
}

}  // namespace legmotion
