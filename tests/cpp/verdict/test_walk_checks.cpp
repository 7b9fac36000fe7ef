// WalkChecks (the in-process verdict of check_run.py): the multi-body ZMP's finite differences on
// synthetic motions with a known answer, the incremental computation against a batch one, each
// check failing on a crafted violation (and naming itself in `failure`), the expected collision of
// the conventional baseline, and an allocation-free add().
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/hrp2like.hpp"
#include "legmotion/model/whole_body.hpp"
#include "legmotion/pattern_generator.hpp"
#include "legmotion/verdict/walk_checks.hpp"

namespace legmotion {
namespace {

constexpr double kDt = 0.005;

// The settled half-sitting posture of the generator on a stance 0.19 m wide (row 0 of a walk).
const CycleOutput& standing() {
  static const CycleOutput out = [] {
    PatternGenerator g(testing::hrp2like_config(), GeneratorSettings(), Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0});
    return g.output();
  }();
  return out;
}

const WholeBodyModel& whole_body() {
  static const WholeBodyModel m(testing::hrp2like_config());
  return m;
}

// A row at time t: the waist and joints given, the soles from the whole-body kinematics (as a
// generator would report them), zmp_ref given.
CycleOutput row(double t, const Eigen::Isometry3d& waist, const Vector12& q, const Eigen::Vector2d& zmp_ref) {
  CycleOutput o = standing();
  o.t = t;
  o.waist = waist;
  o.q = q;
  WholeBodyFrames f;
  f.resize(whole_body().n_spheres());
  whole_body().frames(waist, q, f);
  o.sole[0] = f.sole[0];
  o.sole[1] = f.sole[1];
  o.zmp_ref = zmp_ref;
  o.cog = whole_body().com(waist, q);
  return o;
}

Eigen::Vector2d com_xy(const CycleOutput& o) { return whole_body().com(o.waist, o.q).head<2>(); }

WalkChecks make_checks(const CheckLimits& limits = CheckLimits(), double ds = 0.03,
                       const RobotConfig& robot = testing::hrp2like_config()) {
  return WalkChecks(robot, kDt, ds, limits, 4096, 16);
}

// n rows of a motion: the waist and joints as functions of t.
using Motion = std::function<void(double t, Eigen::Isometry3d& waist, Vector12& q)>;
void feed(WalkChecks& w, int n, const Motion& motion, SupportLabel label = SupportLabel::Double,
          const Eigen::Vector2d* zmp_ref = nullptr) {
  for (int k = 0; k < n; ++k) {
    const double t = k * kDt;
    Eigen::Isometry3d waist = standing().waist;
    Vector12 q = standing().q;
    motion(t, waist, q);
    const CycleOutput o = row(t, waist, q, zmp_ref ? *zmp_ref : com_xy(standing()));
    w.add(o, label);
  }
}
const Motion kStill = [](double, Eigen::Isometry3d&, Vector12&) {};

// numpy.gradient of a sequence (uniform spacing dt, first-order ends), written independently.
std::vector<Eigen::Vector3d> gradient(const std::vector<Eigen::Vector3d>& f, double dt) {
  const std::size_t n = f.size();
  std::vector<Eigen::Vector3d> g(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (i == 0) g[i] = (f[1] - f[0]) / dt;
    else if (i == n - 1) g[i] = (f[n - 1] - f[n - 2]) / dt;
    else g[i] = (f[i + 1] - f[i - 1]) / (2 * dt);
  }
  return g;
}

TEST(WalkChecks, StandingStillHasItsZmpAtTheComProjection) {
  WalkChecks w = make_checks();
  const Eigen::Vector2d c = com_xy(standing());
  feed(w, 60, kStill, SupportLabel::Double, &c);
  ASSERT_EQ(w.rows(), 60u);
  for (Eigen::Index k = 0; k < 60; ++k) EXPECT_NEAR((w.zmp().row(k).transpose() - c).norm(), 0.0, 1e-12) << k;
  const WalkVerdict v = w.verdict({});
  EXPECT_TRUE(v.success) << v.failure;
  EXPECT_TRUE(v.failure.empty());
  EXPECT_NEAR(v.check("support_slide").value, 0.0, 1e-15);
  EXPECT_NEAR(v.check("multibody_zmp_vs_ref_p995").value, 0.0, 1e-12);
  EXPECT_NEAR(v.check("kinematic_mismatch").value, 0.0, 1e-12);
  // The row's sphere distance is the generator's own (another kinematics of the same URDF).
  EXPECT_NEAR(v.check("min_distance").value, standing().min_distance, 1e-12);
  EXPECT_NEAR(w.last().min_distance, standing().min_distance, 1e-12);
  // The soles stand on the ground: the lowest corner is at z = 0.
  EXPECT_NEAR(v.check("lowest_sole_corner").value, 0.0, 1e-9);
  // The ZMP sits between the feet, inside the double-support polygon (the check's value is
  // max(0, distance outside), as check_run.py's).
  EXPECT_LT(w.last().zmp_outside, -0.02);
  EXPECT_EQ(v.check("zmp_outside_support_max").value, 0.0);
  EXPECT_EQ(v.zmp_samples, 60 - 2 - 2 * 3);
}

// Rigid translation with constant acceleration a along x: the COM's acceleration is a exactly
// (central second differences are exact on quadratics), the angular momentum about the COM is
// zero, so p_x = c_x - c_z a / g on every row whose differences are all central.
TEST(WalkChecks, KnownComAccelerationGivesTheCartTableZmp) {
  WalkChecks w = make_checks();
  const double a = 0.8;
  const Motion motion = [&](double t, Eigen::Isometry3d& waist, Vector12&) { waist.translation().x() += 0.5 * a * t * t; };
  const int n = 40;
  feed(w, n, motion);
  for (int k = 3; k <= n - 4; ++k) {
    Eigen::Isometry3d waist = standing().waist;
    Vector12 q = standing().q;
    motion(k * kDt, waist, q);
    const Eigen::Vector3d c = whole_body().com(waist, q);
    EXPECT_NEAR(w.zmp()(k, 0), c.x() - c.z() * a / 9.81, 1e-8) << k;
    EXPECT_NEAR(w.zmp()(k, 1), c.y(), 1e-8) << k;
  }
}

// A rigid rotation about the vertical axis through the COM at a constant rate w: the COM stays put
// and L turns with the body, L' = w z x L, so p = c - (L'_y, -L'_x) / (m g). L is taken from the
// exact twist; the finite differences must reproduce it (checks the angular-momentum path and the
// free-flyer velocity of pinocchio::difference, exact for a constant twist).
TEST(WalkChecks, SteadyTurnAboutTheComMovesTheZmpByTheGyroscopicTerm) {
  WalkChecks w = make_checks();
  const WholeBodyModel& m = whole_body();
  const Eigen::Vector3d c0 = m.com(standing().waist, standing().q);
  const double rate = 0.7;  // [rad/s]
  const Motion motion = [&](double t, Eigen::Isometry3d& waist, Vector12&) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(rate * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    waist.translation() = c0 + R * (standing().waist.translation() - c0);
    waist.linear() = R * standing().waist.linear();
  };
  feed(w, 40, motion);
  for (int k = 3; k <= 36; ++k) {
    Eigen::Isometry3d waist = standing().waist;
    Vector12 q = standing().q;
    motion(k * kDt, waist, q);
    const Eigen::Vector3d omega = rate * Eigen::Vector3d::UnitZ();
    Vector18 v = Vector18::Zero();
    v.head<3>() = waist.linear().transpose() * omega.cross(waist.translation() - c0);
    v.segment<3>(3) = waist.linear().transpose() * omega;
    const CentroidalMomentum h = m.centroidal_momentum(waist, q, v);
    EXPECT_NEAR((h.com - c0).norm(), 0.0, 1e-12);
    const Eigen::Vector3d ld = omega.cross(h.angular);
    const Eigen::Vector2d p(c0.x() - ld.y() / (m.total_mass() * 9.81), c0.y() + ld.x() / (m.total_mass() * 9.81));
    EXPECT_NEAR((w.zmp().row(k).transpose() - p).norm(), 0.0, 1e-9) << k;
  }
}

// The incremental ZMP (revised as rows arrive) equals a batch computation written from the
// checker's formulas, on every row, for a motion of the legs and waist.
TEST(WalkChecks, IncrementalZmpEqualsTheBatchFormula) {
  WalkChecks w = make_checks();
  const Motion motion = [](double t, Eigen::Isometry3d& waist, Vector12& q) {
    waist.translation().x() += 0.05 * std::sin(3.0 * t);
    waist.translation().y() += 0.03 * std::sin(5.0 * t + 0.3);
    waist.linear() = Eigen::AngleAxisd(0.2 * std::sin(2.0 * t), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                     Eigen::AngleAxisd(0.05 * std::sin(4.0 * t), Eigen::Vector3d::UnitX()).toRotationMatrix() *
                     waist.linear();
    for (int j = 0; j < 12; ++j) q[j] += 0.1 * std::sin((1.0 + 0.3 * j) * t + j);
  };
  const int n = 50;
  std::vector<Eigen::Isometry3d> W(n);
  std::vector<Vector12> Q(n);
  for (int k = 0; k < n; ++k) {
    W[k] = standing().waist;
    Q[k] = standing().q;
    motion(k * kDt, W[k], Q[k]);
  }
  for (int stop : {6, 9, n}) {  // the revisions at the end, then the final values
    WalkChecks wi = make_checks();
    feed(wi, stop, motion);
    const WholeBodyModel& m = whole_body();
    std::vector<Eigen::Vector3d> com, ang;
    for (int k = 1; k < stop - 1; ++k) {
      const Vector18 v = m.velocity_between(W[k - 1], Q[k - 1], W[k + 1], Q[k + 1], 2 * kDt);
      const CentroidalMomentum h = m.centroidal_momentum(W[k], Q[k], v);
      com.push_back(h.com);
      ang.push_back(h.angular);
    }
    const auto cdd = gradient(gradient(com, kDt), kDt);
    const auto ld = gradient(ang, kDt);
    const double mass = m.total_mass();
    for (std::size_t j = 0; j < com.size(); ++j) {
      const double zx = com[j][0] - (mass * com[j][2] * cdd[j][0] + ld[j][1]) / (mass * (9.81 + cdd[j][2]));
      const double zy = com[j][1] - (mass * com[j][2] * cdd[j][1] - ld[j][0]) / (mass * (9.81 + cdd[j][2]));
      EXPECT_NEAR(wi.zmp()(j + 1, 0), zx, 1e-12) << stop << " " << j;
      EXPECT_NEAR(wi.zmp()(j + 1, 1), zy, 1e-12) << stop << " " << j;
    }
  }
}

TEST(WalkChecks, ZmpOfARowIsFinalThreeRowsLater) {
  WalkChecks w = make_checks();
  for (int k = 0; k < 12; ++k) {
    w.add(row(k * kDt, standing().waist, standing().q, Eigen::Vector2d::Zero()), SupportLabel::Double);
    EXPECT_EQ(w.last().row, k);
    EXPECT_EQ(w.last().zmp_row, k >= 4 ? k - 3 : -1);
  }
}

TEST(WalkChecks, TheVelocityBetweenTwoConfigurationsIsExactForAConstantTwist) {
  // Joint rates are plain differences; the root's is log6 of the relative pose, in its frame.
  const WholeBodyModel& m = whole_body();
  Eigen::Isometry3d a = standing().waist, b = a;
  b.translation() += a.linear() * Eigen::Vector3d(0.01, -0.02, 0.005);
  Vector12 qa = standing().q, qb = qa;
  qb[3] += 0.01;
  const Vector18 v = m.velocity_between(a, qa, b, qb, 0.01);
  EXPECT_NEAR((v.head<3>() - Eigen::Vector3d(1.0, -2.0, 0.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(v.segment<3>(3).norm(), 0.0, 1e-12);
  EXPECT_NEAR(v[6 + 3], 1.0, 1e-12);
}

// ---- each check fails on a crafted violation and names itself in `failure`

TEST(WalkChecks, JointBeyondItsLimitFails) {
  WalkChecks w = make_checks();
  const double hi = whole_body().upper_limits()[3];
  feed(w, 30, [&](double t, Eigen::Isometry3d&, Vector12& q) {
    if (t > 0.05) q[3] = hi + 1e-5;
  });
  const WalkVerdict v = w.verdict({});
  EXPECT_NEAR(v.check("joint_limit_violation_rad").value, 1e-5, 1e-12);
  EXPECT_FALSE(v.check("joint_limit_violation_rad").passed);
  EXPECT_EQ(v.failure, "joint limits violated by 1.00e-05 rad");
}

TEST(WalkChecks, JointTooFastFails) {
  WalkChecks w = make_checks();
  const double vmax = whole_body().velocity_limits()[0];
  feed(w, 10, [&](double t, Eigen::Isometry3d&, Vector12& q) { q[0] += 1.1 * vmax * t; });
  const WalkVerdict v = w.verdict({});
  EXPECT_NEAR(v.check("max_joint_velocity_ratio").value, 1.1, 1e-9);
  EXPECT_EQ(v.failure, "joint velocity ratio 1.100 > 1");
  EXPECT_NEAR(w.last().velocity_ratio, 1.1, 1e-9);
}

TEST(WalkChecks, LegsCloserThanTheSafetyDistanceFail) {
  const double d = standing().min_distance;
  WalkChecks w = make_checks(CheckLimits(), d + 0.002);  // d_s - 1 mm above the legs' distance
  feed(w, 20, kStill);
  const WalkVerdict v = w.verdict({});
  EXPECT_FALSE(v.check("min_distance").passed);
  EXPECT_EQ(v.failure.rfind("legs came to ", 0), 0u) << v.failure;
  EXPECT_NE(v.failure.find("(t=0.0)"), std::string::npos) << v.failure;
  WalkChecks ok = make_checks(CheckLimits(), d + 0.0009);  // within the 1 mm tolerance
  feed(ok, 20, kStill);
  EXPECT_TRUE(ok.verdict({}).success) << ok.verdict({}).failure;
}

TEST(WalkChecks, ExpectedCollisionIsAnExperimentSuccessNotAWalkSuccess) {
  CheckLimits expect;
  expect.expect_collision = true;
  const double d = standing().min_distance;
  WalkChecks collided = make_checks(expect, d + 0.01);
  feed(collided, 20, kStill);
  WalkVerdict v = collided.verdict({});
  EXPECT_TRUE(v.expectation_met);
  EXPECT_FALSE(v.success);
  EXPECT_EQ(v.failure.rfind("legs came to ", 0), 0u) << v.failure;
  EXPECT_FALSE(v.check("min_sole_gap").enforced);
  EXPECT_FALSE(v.check("multibody_zmp_vs_ref_p995").enforced);

  WalkChecks apart = make_checks(expect, d - 0.01);
  feed(apart, 20, kStill);
  v = apart.verdict({});
  EXPECT_FALSE(v.expectation_met);
  EXPECT_FALSE(v.success);
  EXPECT_EQ(v.failure.rfind("baseline expected to violate d_s but min distance ", 0), 0u) << v.failure;
  // The same rows judged without the expectation.
  EXPECT_TRUE(apart.verdict({}, "", CheckLimits()).success);
}

TEST(WalkChecks, StandingSoleSlidingFails) {
  WalkChecks w = make_checks();
  feed(w, 30, [](double t, Eigen::Isometry3d& waist, Vector12&) {
    if (t > 0.07) waist.translation().x() += 2e-4;  // both standing soles move by 0.2 mm
  });
  const WalkVerdict v = w.verdict({});
  EXPECT_NEAR(v.check("support_slide").value, 2e-4, 1e-12);
  EXPECT_EQ(v.failure, "a standing sole slid or turned by 0.200 mm (rotation counted as 0.1 m x rad)");
  WalkChecks turn = make_checks();
  feed(turn, 30, [](double t, Eigen::Isometry3d& waist, Vector12&) {
    if (t > 0.07) waist.linear() = Eigen::AngleAxisd(0.002, Eigen::Vector3d::UnitZ()).toRotationMatrix() * waist.linear();
  });
  // A turn by 2 mrad about the waist moves each sole by about 0.1 m x 2 mrad and turns it by
  // 2 mrad (counted as 0.2 mm).
  EXPECT_GE(turn.verdict({}).check("support_slide").value, 2e-4 - 1e-9);
}

TEST(WalkChecks, SoleBelowTheGroundFails) {
  WalkChecks w = make_checks();
  feed(w, 20, [](double, Eigen::Isometry3d& waist, Vector12&) { waist.translation().z() -= 0.002; });
  const WalkVerdict v = w.verdict({});
  EXPECT_NEAR(v.check("lowest_sole_corner").value, -0.002, 1e-9);
  EXPECT_EQ(v.failure, "a sole corner went 2.00 mm below the ground");
}

// A walk of one step in labels: double, right swinging (label left), double again: one landing
// of the right foot, where it stands.
// The COM of the static posture is between the feet, outside a single sole: the support polygon
// check is relaxed in these landing tests.
CheckLimits landing_limits() {
  CheckLimits l;
  l.zmp_support_margin = 1.0;
  return l;
}

WalkChecks one_landing(std::size_t rows_single = 10) {
  WalkChecks w = make_checks(landing_limits());
  for (std::size_t k = 0; k < 40; ++k) {
    const SupportLabel l = (k >= 10 && k < 10 + rows_single) ? SupportLabel::Left : SupportLabel::Double;
    w.add(row(k * kDt, standing().waist, standing().q, com_xy(standing())), l);
    if (k == 10 + rows_single) {
      EXPECT_TRUE(w.last().landed);
    } else {
      EXPECT_FALSE(w.last().landed) << k;
    }
  }
  return w;
}

RealizedFootstep right_footprint() {
  RealizedFootstep f;
  f.step = 0;
  f.side = Side::Right;
  const Eigen::Isometry3d& M = standing().sole[1];
  f.given = f.realized = Pose2{M.translation().x(), M.translation().y(), std::atan2(M.linear()(1, 0), M.linear()(0, 0))};
  f.landed = true;
  return f;
}

TEST(WalkChecks, LandingOnTheRealizedFootprintPasses) {
  const WalkChecks w = one_landing();
  const WalkVerdict v = w.verdict({right_footprint()});
  EXPECT_TRUE(v.success) << v.failure;
  EXPECT_NEAR(v.check("landing_error").value, 0.0, 1e-9);
  EXPECT_GT(v.check("min_sole_gap").value, 0.04);
  EXPECT_EQ(v.check("landings").value, 1.0);
}

TEST(WalkChecks, LandingsAndFootprintsMustAgree) {
  const WalkChecks w = one_landing();
  WalkVerdict v = w.verdict({});
  EXPECT_EQ(v.failure, "1 landings in trajectory vs 0 footprints");

  RealizedFootstep off = right_footprint();
  off.realized.x += 0.002;
  off.given = off.realized;
  v = w.verdict({off});
  EXPECT_NEAR(v.check("landing_error").value, 0.002, 1e-9);
  EXPECT_EQ(v.failure, "a sole landed 2.00 mm from its realized footprint");

  RealizedFootstep wrong_side = right_footprint();
  wrong_side.side = Side::Left;
  v = w.verdict({wrong_side});
  EXPECT_EQ(v.failure, "step 0 side left but right landed");

  RealizedFootstep turned = right_footprint();
  turned.realized.yaw = turned.given.yaw = 0.6 * M_PI / 180.0;
  v = w.verdict({turned});
  EXPECT_FALSE(v.check("landing_yaw_deg").passed);
  EXPECT_EQ(v.failure, "step 0 yaw off by 0.60 deg");

  RealizedFootstep moved = right_footprint();
  moved.given.x += 0.05;  // realized differs from given, but no reason given
  v = w.verdict({moved});
  EXPECT_EQ(v.failure, "step 0: realized differs from given but modified_by=[]");
  moved.by_overlap = true;
  EXPECT_TRUE(w.verdict({moved}).success) << w.verdict({moved}).failure;
  RealizedFootstep same = right_footprint();
  same.by_reach = true;  // same pose: written without a reason, consistent
  EXPECT_TRUE(w.verdict({same}).success);
}

TEST(WalkChecks, LandingTiltedFails) {
  WalkChecks w = make_checks(landing_limits());
  for (std::size_t k = 0; k < 30; ++k) {
    const SupportLabel l = (k >= 10 && k < 20) ? SupportLabel::Left : SupportLabel::Double;
    Vector12 q = standing().q;
    if (k >= 10) q[5] += 0.02;  // right ankle roll while it swings: the right sole lands tilted
    w.add(row(k * kDt, standing().waist, q, com_xy(standing())), l);
  }
  const WalkVerdict v = w.verdict({right_footprint()});
  EXPECT_FALSE(v.check("landing_tilt_deg").passed);
  EXPECT_NEAR(v.check("landing_tilt_deg").value, 0.02 * 180 / M_PI, 1e-6);
  EXPECT_TRUE(v.check("support_slide").passed);  // it stands still before and after its swing
  // Rolled about the ankle axis (0.105 m above the sole), its edge dips 0.069 sin(0.02) ~ 1.4 mm.
  EXPECT_FALSE(v.check("lowest_sole_corner").passed);
  EXPECT_EQ(v.failure.rfind("a sole corner went 1.", 0), 0u) << v.failure;
}

TEST(WalkChecks, OverlappingFootprintsFail) {
  RobotConfig big = testing::hrp2like_config();
  big.sole_polygon = {{0.14, 0.12}, {-0.077, 0.12}, {-0.077, -0.12}, {0.14, -0.12}};  // wider than the stance
  WalkChecks w(big, kDt, 0.03, landing_limits(), 256, 4);
  for (std::size_t k = 0; k < 30; ++k)
    w.add(row(k * kDt, standing().waist, standing().q, com_xy(standing())),
          k >= 10 && k < 20 ? SupportLabel::Left : SupportLabel::Double);
  const WalkVerdict v = w.verdict({right_footprint()});
  // Soles 0.19 m apart, 0.24 m wide: they overlap by 0.05 m.
  EXPECT_NEAR(v.check("min_sole_gap").value, -0.05, 1e-6);
  EXPECT_EQ(v.failure, "realized footprints overlap (gap -0.0500 m)");
}

TEST(WalkChecks, ZmpFarFromItsReferenceFails) {
  WalkChecks w = make_checks();
  const Eigen::Vector2d ref = com_xy(standing()) + Eigen::Vector2d(0.0, 0.05);
  feed(w, 40, kStill, SupportLabel::Double, &ref);
  const WalkVerdict v = w.verdict({});
  EXPECT_NEAR(v.check("multibody_zmp_vs_ref_p995").value, 0.05, 1e-9);
  EXPECT_EQ(v.failure, "multi-body ZMP off the reference by 5.0 cm (99.5th percentile)");
  EXPECT_NEAR(w.last().zmp_error, 0.05, 1e-9);
}

TEST(WalkChecks, ZmpOutsideTheStandingSoleFails) {
  // Standing on the left foot alone with the COM between the feet: the ZMP is 0.095 m from the
  // left sole's centre line, 0.026 m beyond its 0.069 m half width.
  WalkChecks w = make_checks();
  const Eigen::Vector2d c = com_xy(standing());
  feed(w, 40, kStill, SupportLabel::Left, &c);
  const WalkVerdict v = w.verdict({});
  const double expected = (standing().sole[0].translation().y() - c.y()) - 0.069;
  EXPECT_NEAR(v.check("zmp_outside_support_max").value, expected, 1e-9);
  EXPECT_NEAR(w.last().zmp_outside, expected, 1e-9);
  EXPECT_EQ(v.failure.rfind("ZMP leaves the support polygon by 2.", 0), 0u) << v.failure;
}

TEST(WalkChecks, ZmpOutsideIsMeasuredOnTheStandingFootsOwnPolygon) {
  // Issue 12: per-foot sole polygons reach the support-polygon check. The left foot's own outline
  // reaches 0.12 m inward (toward -y in its frame), past the COM between the feet; the right
  // foot keeps the 0.138 m rectangle. Standing on the left with the COM between the feet is then
  // inside; standing on the right is 0.026 m outside, as with one polygon for both feet.
  RobotConfig robot = testing::hrp2like_config();
  robot.sole_polygons[static_cast<int>(Side::Left)] = {{0.14, 0.069}, {-0.077, 0.069}, {-0.077, -0.12}, {0.14, -0.12}};
  const Eigen::Vector2d c = com_xy(standing());
  WalkChecks left = make_checks(CheckLimits(), 0.03, robot);
  feed(left, 40, kStill, SupportLabel::Left, &c);
  const WalkVerdict vl = left.verdict({});
  EXPECT_EQ(vl.check("zmp_outside_support_max").value, 0.0);
  EXPECT_TRUE(vl.check("zmp_outside_support_max").passed);
  WalkChecks right = make_checks(CheckLimits(), 0.03, robot);
  feed(right, 40, kStill, SupportLabel::Right, &c);
  const WalkVerdict vr = right.verdict({});
  const double expected = (c.y() - standing().sole[1].translation().y()) - 0.069;
  EXPECT_NEAR(vr.check("zmp_outside_support_max").value, expected, 1e-9);
  EXPECT_FALSE(vr.check("zmp_outside_support_max").passed);
}

TEST(WalkChecks, NonFiniteValuesFail) {
  WalkChecks w = make_checks();
  feed(w, 10, kStill);
  CycleOutput o = row(10 * kDt, standing().waist, standing().q, Eigen::Vector2d::Zero());
  o.cog.x() = std::nan("");
  w.add(o, SupportLabel::Double);
  const WalkVerdict v = w.verdict({});
  EXPECT_EQ(v.failure, "non-finite values in ['cog']");
}

TEST(WalkChecks, AStopReasonComesFirst) {
  WalkChecks w = make_checks();
  feed(w, 20, kStill);
  const WalkVerdict v = w.verdict({}, "step 1 (left): the swing sole stopped");
  EXPECT_FALSE(v.completed);
  EXPECT_FALSE(v.success);
  EXPECT_FALSE(v.expectation_met);
  EXPECT_EQ(v.failure, "step 1 (left): the swing sole stopped");
}

TEST(WalkChecks, LimitsAreValidated) {
  CheckLimits l;
  l.zmp_edge_samples = 1;
  EXPECT_THROW(l.validate(), InvalidArgument);
  l = CheckLimits();
  l.zmp_error = -1.0;
  try {
    l.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "zmp_error");
  }
  EXPECT_THROW(WalkChecks(testing::hrp2like_config(), 0.0, 0.03), InvalidArgument);
}

TEST(WalkChecks, AddDoesNotAllocate) {
  WalkChecks w = make_checks();
  std::vector<CycleOutput> rows;
  for (int k = 0; k < 400; ++k) {
    Eigen::Isometry3d waist = standing().waist;
    waist.translation().x() += 0.001 * k;
    rows.push_back(row(k * kDt, waist, standing().q, Eigen::Vector2d::Zero()));
  }
  testing::ScopedAllocationCount counting;
  for (int k = 0; k < 400; ++k) w.add(rows[static_cast<std::size_t>(k)], k % 100 < 50 ? SupportLabel::Left : SupportLabel::Double);
  const testing::AllocationCount c = counting.stop();
  EXPECT_EQ(c.total(), 0) << c.new_calls << " operator new, " << c.malloc_calls << " malloc";
  EXPECT_EQ(w.rows(), 400u);
}

// ---- owned by the pattern generator

PatternGenerator two_steps(const GeneratorSettings& s = GeneratorSettings()) {
  PatternGenerator g(testing::hrp2like_config(), s, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}, 0.5, 0.5);
  for (int i = 0; i < 2; ++i) {
    Footstep f;
    f.side = i == 0 ? Side::Right : Side::Left;
    f.pose = Pose2{0.15 * (i + 1), f.side == Side::Right ? -0.095 : 0.095, 0.0};
    g.add_footstep(f);
  }
  return g;
}

TEST(WalkChecks, PatternGeneratorFeedsEveryRow) {
  PatternGenerator g = two_steps();
  ASSERT_TRUE(g.has_checks());
  EXPECT_EQ(g.checks().rows(), 1u);  // row 0: the initial state
  std::size_t rows = 1;
  int landed = 0;
  while (!g.finished()) {
    const CycleOutput& o = g.step();
    ++rows;
    ASSERT_EQ(g.checks().rows(), rows);
    EXPECT_EQ(g.checks().last().t, o.t);
    EXPECT_EQ(g.checks().last().support, support_label(o, g.plan()));
    EXPECT_NEAR(g.checks().last().min_distance, o.min_distance, 1e-9);
    EXPECT_LT(g.checks().last().kinematic_mismatch, 1e-9);
    EXPECT_GE(o.time_us.checks, 0.0);
    EXPECT_GE(o.time_us.total, o.time_us.checks);
    landed += g.checks().last().landed;
  }
  EXPECT_EQ(landed, 2);
  const WalkVerdict v = g.checks().verdict(g.footprints(), g.failure());
  EXPECT_TRUE(v.success) << v.failure;
  EXPECT_EQ(v.checks.size(), 17u);
}

TEST(WalkChecks, PatternGeneratorWithoutChecks) {
  GeneratorSettings s;
  s.checks = false;
  PatternGenerator g = two_steps(s);
  EXPECT_FALSE(g.has_checks());
  EXPECT_THROW(g.checks(), InvalidArgument);
  const CycleOutput& o = g.step();
  EXPECT_EQ(o.time_us.checks, 0.0);
}

TEST(WalkChecks, SupportLabelIsTheFootThatDoesNotSwing) {
  FootstepPlan plan(Pose2{0, 0.1, 0}, Pose2{0, -0.1, 0}, 0.5, 0.5);
  Footstep f;
  f.side = Side::Left;
  plan.push_back(f);
  CycleOutput o;
  o.phase = plan.phase_at(0.6);
  o.support = Side::Left;  // the generator's own field (frame of the QP) is not used
  EXPECT_EQ(support_label(o, plan), SupportLabel::Right);
  o.phase = plan.phase_at(0.1);
  EXPECT_EQ(support_label(o, plan), SupportLabel::Double);
  EXPECT_STREQ(to_string(SupportLabel::Double), "double");
}

}  // namespace
}  // namespace legmotion

namespace legmotion {
namespace {

// The robot edits of a config (sole frames added by offset, joint limit overrides) are the robot
// check_run.py reads from write_robot_urdf's URDF: the whole-body model applies them too.
TEST(WholeBodyModel, AppliesTheConfigsSoleOffsetsAndLimitOverrides) {
  RobotConfig edited = testing::hrp2like_config();
  for (int s = 0; s < 2; ++s) {
    edited.sole_offsets[s].parent_link = edited.sole_frames[s];  // a copy of the sole frame, 1 cm lower
    edited.sole_offsets[s].xyz = Eigen::Vector3d(0.0, 0.0, -0.01);
    edited.sole_frames[s] += "_lowered";
  }
  JointLimitOverride knee;
  knee.velocity = 1.5;
  edited.joint_limits["RLEG_KNEE"] = knee;
  const WholeBodyModel m(edited);
  EXPECT_EQ(m.velocity_limits()[3], 1.5);
  EXPECT_EQ(m.velocity_limits()[9], whole_body().velocity_limits()[9]);
  WholeBodyFrames a, b;
  a.resize(m.n_spheres());
  b.resize(m.n_spheres());
  m.frames(standing().waist, standing().q, a);
  whole_body().frames(standing().waist, standing().q, b);
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector3d lowered = b.sole[s] * Eigen::Vector3d(0.0, 0.0, -0.01);
    EXPECT_NEAR((a.sole[s].translation() - lowered).norm(), 0.0, 1e-12);
    EXPECT_NEAR((a.sole[s].linear() - b.sole[s].linear()).norm(), 0.0, 1e-12);
  }
  EXPECT_NEAR((a.sphere_centers - b.sphere_centers).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace legmotion

namespace legmotion {
namespace {

// Outlines with many collinear vertices (32 per foot, 64 hull points in double support) give
// the support polygon of the plain rectangle.
TEST(WalkChecks, CollinearOutlineVerticesLeaveTheSupportPolygonAlone) {
  RobotConfig dense = testing::hrp2like_config();
  dense.sole_polygon.clear();
  const double x0 = -0.077, x1 = 0.14, y0 = -0.069, y1 = 0.069;
  for (int k = 0; k < 8; ++k) dense.sole_polygon.emplace_back(x0 + (x1 - x0) * k / 8.0, y0);
  for (int k = 0; k < 8; ++k) dense.sole_polygon.emplace_back(x1, y0 + (y1 - y0) * k / 8.0);
  for (int k = 0; k < 8; ++k) dense.sole_polygon.emplace_back(x1 - (x1 - x0) * k / 8.0, y1);
  for (int k = 0; k < 8; ++k) dense.sole_polygon.emplace_back(x0, y1 - (y1 - y0) * k / 8.0);
  const Eigen::Vector2d c = com_xy(standing());
  for (SupportLabel label : {SupportLabel::Left, SupportLabel::Double}) {
    WalkChecks plain = make_checks(), many(dense, kDt, 0.03, CheckLimits(), 256, 4);
    feed(plain, 20, kStill, label, &c);
    feed(many, 20, kStill, label, &c);
    EXPECT_NEAR(many.last().zmp_outside, plain.last().zmp_outside, 1e-12);
  }
}

}  // namespace
}  // namespace legmotion
