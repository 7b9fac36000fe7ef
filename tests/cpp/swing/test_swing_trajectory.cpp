// Swing reference generator: landing reached exactly, continuity bounds, half-line, freeze window,
// no allocation per cycle.
#include "legmotion/swing/swing_trajectory.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/soles.hpp"

using namespace legmotion;
using Eigen::Vector2d;
using legmotion::testing::hrp2_sole;

namespace {

constexpr double kDt = 0.005;
constexpr double kSingleSupport = 0.7;
constexpr double kStepHeight = 0.07;

struct Sample {
  SwingReference ref;
  Vector2d target;
  double horizon;
  double jerk_bound[2];  // per axis, of the step that produced ref
  bool crossed_path;     // chosen path crosses the outside half-line
};

// Runs a whole swing; `landing_at(k, current)` may return a new landing before update k.
template <class F>
std::vector<Sample> run(SwingTrajectory& tr, F landing_at) {
  std::vector<Sample> out;
  int k = 0;
  while (!tr.finished()) {
    Pose2 l = tr.landing();
    if (landing_at(k, l)) tr.set_landing(l);
    const SwingReference before = tr.reference();
    const SwingReference& r = tr.update();
    Sample s;
    s.ref = r;
    s.target = tr.target();
    s.horizon = tr.horizon();
    for (int i = 0; i < 2; ++i) {
      const HoffArbibState st{before.position[i], before.velocity[i], before.acceleration[i]};
      s.jerk_bound[i] = hoff_arbib_jerk_bound(s.horizon, s.target[i], kDt, st);
    }
    s.crossed_path = tr.chosen_path().crosses_half_line(tr.half_line_origin(), tr.half_line_direction());
    out.push_back(s);
    ++k;
  }
  return out;
}

bool trajectory_crosses(const std::vector<Sample>& samples, const Vector2d& start,
                        const Vector2d& origin, const Vector2d& dir) {
  SwingPath seg;
  Vector2d prev = start;
  for (const Sample& s : samples) {
    seg.clear();
    seg.push_back(prev);
    seg.push_back(s.ref.position.head<2>());
    if (seg.crosses_half_line(origin, dir)) return true;
    prev = s.ref.position.head<2>();
  }
  return false;
}

void expect_at_landing(const SwingReference& r, const Pose2& landing) {
  EXPECT_EQ(r.position.x(), landing.x);
  EXPECT_EQ(r.position.y(), landing.y);
  EXPECT_EQ(r.position.z(), 0.0);
  EXPECT_EQ(r.velocity.norm(), 0.0);
  EXPECT_EQ(r.acceleration.norm(), 0.0);
  EXPECT_EQ(r.yaw, landing.yaw);
  EXPECT_EQ(r.yaw_rate, 0.0);
  EXPECT_EQ(r.yaw_acc, 0.0);
}

}  // namespace

TEST(SwingSettings, ValidateNamesTheField) {
  auto field_of = [](SwingSettings s) -> std::string {
    try {
      s.validate();
    } catch (const InvalidArgument& e) {
      return e.field();
    }
    return "";
  };
  SwingSettings s;
  EXPECT_EQ(field_of(s), "");
  s.control_period = 0;
  EXPECT_EQ(field_of(s), "control_period");
  s = {};
  s.t_offset_ratio = 1.0;
  EXPECT_EQ(field_of(s), "t_offset_ratio");
  s = {};
  s.freeze_window_ratio = s.t_offset_ratio * 0.5;
  EXPECT_EQ(field_of(s), "freeze_window_ratio");
  s = {};
  s.foot_margin = -0.01;
  EXPECT_EQ(field_of(s), "foot_margin");
  s.foot_margin = 1e308;  // refused, not silently ignored (issue 11 item 5)
  EXPECT_EQ(field_of(s), "foot_margin");
  SwingTrajectory tr(hrp2_sole());
  EXPECT_THROW(tr.start(Side::Right, {}, {}, {}, 0.0, 0.07), InvalidArgument);
  EXPECT_THROW(tr.start(Side::Right, {}, {}, {}, 0.7, -0.07), InvalidArgument);
}

TEST(SwingTrajectory, ReachesTheLandingPoseExactly) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> ux(-0.1, 0.35), uy(-0.3, 0.1), uyaw(-0.8, 0.8);
  for (int variant = 0; variant < 3; ++variant) {
    SwingSettings settings;
    settings.planner = variant == 1 ? SwingPlanner::Straight : SwingPlanner::Minkowski;
    settings.smooth_target = variant == 2;
    SwingTrajectory tr(hrp2_sole(), settings);
    for (int trial = 0; trial < 50; ++trial) {
      const Pose2 landing{ux(rng), uy(rng), uyaw(rng)};
      tr.start(Side::Right, {0, 0, 0}, {-0.25, -0.19, 0.1}, landing, kSingleSupport, kStepHeight);
      EXPECT_NEAR(tr.duration(), kSingleSupport, 1e-12);
      int n = 0;
      double z_max = 0;
      while (!tr.finished()) {
        const SwingReference& r = tr.update();
        z_max = std::max(z_max, r.position.z());
        EXPECT_GE(r.position.z(), 0.0);
        ++n;
      }
      EXPECT_EQ(n, 140);
      EXPECT_NEAR(z_max, kStepHeight, 1e-15);  // s = 1/2 is sample 70
      expect_at_landing(tr.reference(), landing);
      EXPECT_EQ(tr.remaining(), 0.0);
      EXPECT_EQ(tr.phase(), 1.0);
      tr.update();  // holds after touch-down
      expect_at_landing(tr.reference(), landing);
      EXPECT_FALSE(tr.set_landing({0, 0, 0}));
    }
  }
}

// The minimum-jerk timing of the target (smooth_target) starts the swing foot more gently: its
// largest horizontal acceleration in the first fifth of the swing is below the constant-speed
// target's, on the same path.
TEST(SwingTrajectory, SmoothTargetStartsGently) {
  const Pose2 landing{0.25, -0.19, 0.0};
  double a_start[2] = {0, 0};
  for (int smooth = 0; smooth < 2; ++smooth) {
    SwingSettings settings;
    settings.smooth_target = smooth == 1;
    SwingTrajectory tr(hrp2_sole(), settings);
    tr.start(Side::Right, {0, 0, 0}, {-0.25, -0.19, 0}, landing, kSingleSupport, kStepHeight);
    for (int k = 0; k < 28; ++k) a_start[smooth] = std::max(a_start[smooth], tr.update().acceleration.head<2>().norm());
    while (!tr.finished()) tr.update();
    expect_at_landing(tr.reference(), landing);
  }
  EXPECT_LT(a_start[1], 0.8 * a_start[0]);
}

TEST(SwingTrajectory, YawTakesTheShortWay) {
  SwingTrajectory tr(hrp2_sole());
  const Pose2 landing{0.25, -0.19, -3.0};
  tr.start(Side::Right, {0, 0, 3.0}, {-0.25, -0.19, 3.0}, landing, kSingleSupport, kStepHeight);
  double prev = 3.0;
  while (!tr.finished()) {
    const double yaw = tr.update().yaw;
    EXPECT_GE(yaw, prev - 1e-15);  // increasing: through pi, not back through 0
    prev = yaw;
  }
  EXPECT_NEAR(wrap_angle(tr.reference().yaw - landing.yaw), 0.0, 1e-12);
  EXPECT_NEAR(tr.reference().yaw, landing.yaw + 2 * M_PI, 1e-12);
}

TEST(SwingTrajectory, ContinuityUnderChangingLandings) {
  // Bounds (derived in docs/swing.md): each cycle is one step of the quintic from the state
  // (x, v, a) to (target, 0, 0) over the horizon T; its jerk on [0, dt] is at most
  //   J = |j0| + |snap0| dt + |crackle| dt^2 / 2,  j0 = 60 e / T^3 - 36 v / T^2 - 9 a / T,
  // so per cycle |da| <= J dt and |dv| <= (|a| + J dt) dt. Vertical: |z'''| <= 384 h / D^3, so the
  // central difference of z matches the velocity within dt^2 * 384 h / D^3 / 6. A landing jump
  // changes the path length by at most the jump, so the target's next step changes by about
  // jump / (periods_left - periods_offset) and |da| by 60 dj / T^3 * dt; twice that is allowed
  // (the path's shape changes too).
  const Pose2 support{0, 0, 0};
  const Pose2 start{-0.25, -0.19, 0};
  const Pose2 landing0{0.25, -0.19, 0.0};
  std::mt19937 rng(32);
  std::normal_distribution<double> step(0.0, 0.001);
  struct Case {
    const char* name;
    int jump_at;
  } cases[] = {{"unchanged landing", -2}, {"random walk 1 mm/cycle", -1}, {"5 cm jump mid-swing", 70}};
  double nominal_da = 0;
  std::vector<Eigen::Vector2d> nominal_da_k, da_k;
  for (const Case& c : cases) {
    SwingTrajectory tr(hrp2_sole());
    tr.start(Side::Right, support, start, landing0, kSingleSupport, kStepHeight);
    int refused = 0;
    const auto samples = run(tr, [&](int k, Pose2& l) {
      if (c.jump_at == -1) {
        l.x += step(rng);
        l.y += step(rng);
        l.yaw += 0.01 * step(rng);
      } else if (k == c.jump_at) {
        l.y += 0.05;
      } else {
        return false;
      }
      if (tr.frozen()) ++refused;
      return true;
    });
    ASSERT_EQ(samples.size(), 140u);
    double da_max = 0, dv_max = 0, a_max = 0, ratio_max = 0;
    da_k.clear();
    SwingReference prev = SwingReference{};
    prev.position << start.x, start.y, 0;
    const double D = kSingleSupport, h = kStepHeight;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const SwingReference& r = samples[k].ref;
      for (int i = 0; i < 2; ++i) {
        const double da = std::abs(r.acceleration[i] - prev.acceleration[i]);
        const double dv = std::abs(r.velocity[i] - prev.velocity[i]);
        const double J = samples[k].jerk_bound[i];
        EXPECT_LE(da, J * kDt * (1 + 1e-9) + 1e-12) << c.name << " k " << k;
        EXPECT_LE(dv, (std::abs(prev.acceleration[i]) + J * kDt) * kDt * (1 + 1e-9) + 1e-12);
        ratio_max = std::max(ratio_max, da / (J * kDt + 1e-300));
      }
      da_k.push_back((r.acceleration - prev.acceleration).head<2>());
      da_max = std::max(da_max, da_k.back().norm());
      dv_max = std::max(dv_max, (r.velocity - prev.velocity).head<2>().norm());
      a_max = std::max(a_max, r.acceleration.head<2>().norm());
      if (k >= 1 && k + 1 < samples.size()) {
        const double central = (samples[k + 1].ref.position.z() - samples[k - 1].ref.position.z()) / (2 * kDt);
        EXPECT_NEAR(central, r.velocity.z(), kDt * kDt * 384 * h / (D * D * D) / 6 + 1e-12);
      }
      prev = r;
    }
    std::printf("%s: max |da| %.3f m/s^2 per cycle, max |dv| %.4f m/s, max |a| %.2f m/s^2, "
                "max |da| / (J dt) %.3f, refused %d\n",
                c.name, da_max, dv_max, a_max, ratio_max, refused);
    // Touch-down: exactly the (last accepted) landing.
    expect_at_landing(samples.back().ref, tr.landing());
    if (c.jump_at == -2) {
      nominal_da = da_max;
      nominal_da_k = da_k;
    }
    if (c.jump_at == 70) {
      EXPECT_EQ(refused, 0);
      // Allowance 2 * 60 * (0.05 / (70 - 28)) / T^3 * dt with T = t_offset = 0.14 s.
      const double T = tr.t_offset();
      const int periods_offset = static_cast<int>(std::lround(T / kDt));
      const double extra = 2 * 60 * (0.05 / (140 - 70 - periods_offset)) / (T * T * T) * kDt;
      std::printf("  jump allowance %.3f m/s^2 per cycle\n", extra);
      EXPECT_NEAR(tr.landing().y, landing0.y + 0.05, 1e-15);
      EXPECT_LE(da_max, nominal_da + extra);
      const std::size_t k = static_cast<std::size_t>(c.jump_at);
      std::printf("  at the jump: |da - da_unchanged| %.3f m/s^2\n", (da_k[k] - nominal_da_k[k]).norm());
      EXPECT_LE((da_k[k] - nominal_da_k[k]).norm(), extra);
    }
    if (c.jump_at == -1) {
      EXPECT_GT(refused, 0);  // the last changes fall in the freeze window
    }
  }
}

TEST(SwingTrajectory, FreezeWindowRefusesLateChanges) {
  SwingTrajectory tr(hrp2_sole());
  const Pose2 landing{0.25, -0.19, 0.0};
  tr.start(Side::Right, {0, 0, 0}, {-0.25, -0.19, 0}, landing, kSingleSupport, kStepHeight);
  EXPECT_NEAR(tr.t_offset(), 0.2 * kSingleSupport, 1e-12);
  EXPECT_NEAR(tr.freeze_window(), 0.25 * kSingleSupport, 1e-12);
  EXPECT_GE(tr.freeze_window(), tr.t_offset());
  while (!tr.finished()) {
    const bool expect_frozen = tr.remaining() <= tr.freeze_window() + 1e-12;
    EXPECT_EQ(tr.frozen(), expect_frozen);
    Pose2 l = tr.landing();
    l.x += 0.001;
    const Pose2 before = tr.landing();
    const bool accepted = tr.set_landing(l);
    EXPECT_EQ(accepted, !expect_frozen);
    if (!accepted) {
      EXPECT_EQ(tr.landing().x, before.x);
    }
    tr.update();
    // Inside the freeze window the reference pursues the landing itself (t_remain <= t_offset
    // comes after the window starts).
    if (tr.horizon() < tr.t_offset() - 1e-12) {
      EXPECT_TRUE(expect_frozen);
    }
  }
  expect_at_landing(tr.reference(), tr.landing());
}

TEST(SwingTrajectory, NeverCrossesTheOutsideHalfLineFig9) {
  // (a)-(c): support left foot at the origin, the right foot from behind-right to landings
  // ahead at lateral positions from normal to crossed. (d): the landing moves mid-swing from a
  // normal to a crossed position and back. Both the chosen path (every cycle) and the reference
  // trajectory stay off the half-line; also mirrored (support right, swing left).
  const ConvexPolygon sole = hrp2_sole();
  for (int mirror = 0; mirror < 2; ++mirror) {
    const double sgn = mirror ? -1 : 1;
    const Side swing = mirror ? Side::Left : Side::Right;
    const Pose2 support{0, 0, 0};
    const Pose2 start{-0.25, sgn * -0.19, 0};
    for (double ly : {-0.19, -0.1, 0.0, 0.05, 0.1}) {
      for (int change = 0; change < 3; ++change) {
        SwingTrajectory tr(sole);
        const Pose2 landing{0.28, sgn * (change ? -0.19 : ly), 0.0};
        tr.start(swing, support, start, landing, kSingleSupport, kStepHeight);
        EXPECT_NEAR((tr.half_line_direction() - Vector2d(0, sgn)).norm(), 0.0, 1e-15);
        const auto samples = run(tr, [&](int k, Pose2& l) {
          if (change == 1 && k == 50) { l.y = sgn * ly; return true; }
          if (change == 2 && k == 40) { l.y = sgn * 0.1; return true; }
          if (change == 2 && k == 80) { l.y = sgn * ly; return true; }
          return false;
        });
        for (const Sample& s : samples) EXPECT_FALSE(s.crossed_path) << "ly " << ly << " change " << change;
        EXPECT_FALSE(trajectory_crosses(samples, {start.x, start.y}, tr.half_line_origin(),
                                        tr.half_line_direction()));
        EXPECT_NEAR(samples.back().ref.position.y(), sgn * ly, 1e-15);
      }
    }
  }
}

TEST(SwingTrajectory, StraightPlannerCrossesWhereMinkowskiGoesAround) {
  // Fig. 10: the right foot starts crossed behind the left support foot and lands crossed ahead.
  const Pose2 support{0, 0, 0}, start{-0.26, 0.06, 0}, landing{0.26, 0.06, 0};
  for (SwingPlanner planner : {SwingPlanner::Minkowski, SwingPlanner::Straight}) {
    SwingSettings s;
    s.planner = planner;
    SwingTrajectory tr(hrp2_sole(), s);
    tr.start(Side::Right, support, start, landing, kSingleSupport, kStepHeight);
    const auto samples = run(tr, [](int, Pose2&) { return false; });
    const bool crosses = trajectory_crosses(samples, {start.x, start.y}, tr.half_line_origin(),
                                            tr.half_line_direction());
    EXPECT_EQ(crosses, planner == SwingPlanner::Straight);
    double deepest = 0;
    for (const Sample& x : samples)
      deepest = std::min(deepest, tr.forbidden_region().signed_distance(x.ref.position.head<2>()));
    std::printf("%s: deepest intrusion into the forbidden region %.4f m\n",
                planner == SwingPlanner::Straight ? "straight" : "minkowski", -deepest);
    // The Minkowski reference cuts corners by less than the 3 cm margin (the soles never touch).
    if (planner == SwingPlanner::Minkowski) {
      EXPECT_GT(deepest, -0.03);
    }
  }
}

TEST(SwingTrajectory, PerCycleCallsDoNotAllocate) {
  SwingTrajectory tr(hrp2_sole());
  tr.start(Side::Right, {0, 0, 0}, {-0.25, -0.19, 0}, {0.25, 0.05, 0.2}, kSingleSupport, kStepHeight);
  legmotion::testing::ScopedAllocationCount counting;
  Pose2 l = tr.landing();
  double sum = 0;
  while (!tr.finished()) {
    l.y -= 0.001;
    tr.set_landing(l);
    sum += tr.update().position.x();
  }
  EXPECT_EQ(counting.stop().total(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(SwingTrajectory, RandomSwingsStayFiniteAndLandExactly) {
  // Random support poses, starts and landings (some inside the forbidden region, which the
  // generator must tolerate even without Section V-A), random landing changes.
  std::mt19937 rng(33);
  std::uniform_real_distribution<double> u(-0.35, 0.35), yaw(-1.0, 1.0), coin(0.0, 1.0);
  std::normal_distribution<double> walk(0.0, 0.003);
  SwingTrajectory tr(hrp2_sole());
  for (int trial = 0; trial < 300; ++trial) {
    const Pose2 support{u(rng), u(rng), yaw(rng)};
    const Side swing = coin(rng) < 0.5 ? Side::Left : Side::Right;
    const Pose2 start{support.x + u(rng), support.y + u(rng), support.yaw + yaw(rng)};
    const Pose2 landing{support.x + u(rng), support.y + u(rng), support.yaw + yaw(rng)};
    tr.start(swing, support, start, landing, 0.3 + coin(rng), 0.05);
    const auto samples = run(tr, [&](int, Pose2& l) {
      if (coin(rng) < 0.3) return false;
      l.x += walk(rng);
      l.y += walk(rng);
      l.yaw += walk(rng);
      return true;
    });
    for (const Sample& s : samples) {
      ASSERT_TRUE(s.ref.position.allFinite() && s.ref.velocity.allFinite() && s.ref.acceleration.allFinite());
      ASSERT_TRUE(std::isfinite(s.ref.yaw));
    }
    expect_at_landing(samples.back().ref, tr.landing());
  }
}
