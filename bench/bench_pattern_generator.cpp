// Time of the control cycle of Fig. 2 (PatternGenerator::step: COG generator, swing-leg generator,
// kinematics, sphere distances, constraint solver, landing modification) over whole walks, its
// split per stage, the batch throughput of whole walks, and the heap allocations per cycle
// (counted by a malloc/operator new interposed in this executable, as in
// tests/cpp/pipeline/test_pattern_generator.cpp).
//
// One walk (the scenario marked `replay 1`) is also recorded cycle by cycle -- joint angles,
// support side, phase, waist and swing-sole references in the support-sole frame -- and replayed
// open loop: RobotModel::compute + LegQp::solve (the part of a cycle that peers solve: kinematics,
// distances, dampers, Eq. 7-9) and the same assembled QPs with ProxQP dense. The recorded problems
// are written for the Python peers (bench/peers.py).
//
// Usage: bench_pattern_generator --out DIR [--passes N] [--batch-passes N] [--replay-passes N]
//                                [--dump FILE] SCENARIO.txt...
// The scenario files are plain text written by bench/bench.py (format: read_scenario()). Writes
// DIR/cpp.json and DIR/replay.txt.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <new>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "legmotion/model/robot_model.hpp"
#include "legmotion/pattern_generator.hpp"
#include "legmotion/solver/leg_qp.hpp"

#ifdef LEGMOTION_HAVE_PROXSUITE
#include <proxsuite/proxqp/dense/dense.hpp>
#endif

// ---- allocation counter: the tests' interposed malloc / operator new, without its GoogleTest case
#define LEGMOTION_ALLOCATION_COUNTER_NO_TEST
#include "fixtures/allocation_counter.hpp"

namespace {
long counted_allocations() {
  const legmotion::testing::AllocationCount c = legmotion::testing::stop_counting_allocations();
  return c.total();
}
}  // namespace

using namespace legmotion;
using Clock = std::chrono::steady_clock;

namespace {

double us(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::micro>(b - a).count(); }

/// A pause between parts of the bench (each at most a few hundred ms of work), outside every
/// timed region. Under SCHED_FIFO the kernel stops a task that ran sched_rt_runtime_us (950 ms)
/// of the last second for the rest of that second (a 50 ms stall in the middle of a walk); the
/// pauses keep the bench under that budget. They are rare: a core that has just been idle runs
/// the next cycles more slowly.
void pause_bench() { std::this_thread::sleep_for(std::chrono::milliseconds(60)); }

// ---- GeneratorSettings by name ------------------------------------------------------------------
// A field is set only if this build's GeneratorSettings has it (the settings struct grows with
// the generator; the scenario files name fields as the Python binding does).
#define BENCH_SETTING(field)                                                                \
  template <typename T>                                                                     \
  auto set_##field(T& s, double v, int) -> decltype(s.field, bool()) {                      \
    s.field = static_cast<std::decay_t<decltype(s.field)>>(v);                              \
    return true;                                                                            \
  }                                                                                         \
  template <typename T>                                                                     \
  bool set_##field(T&, double, long) {                                                      \
    return false;                                                                           \
  }
BENCH_SETTING(control_period)
BENCH_SETTING(collision_avoidance)
BENCH_SETTING(joint_limits)
BENCH_SETTING(minkowski_planner)
BENCH_SETTING(landing_modification)
BENCH_SETTING(soft_waist_height)
BENCH_SETTING(safety_distance)
BENCH_SETTING(interaction_distance)
BENCH_SETTING(damping)
BENCH_SETTING(foot_margin)
BENCH_SETTING(landing_tolerance)
BENCH_SETTING(reach_deadband)
BENCH_SETTING(swing_offset_ratio)
BENCH_SETTING(freeze_window_ratio)
BENCH_SETTING(reach_lookahead)
BENCH_SETTING(lookahead_speedup)
BENCH_SETTING(reach_double_support_gain)
BENCH_SETTING(max_double_support_extension)
BENCH_SETTING(com_feedback)
BENCH_SETTING(landing_prediction)
BENCH_SETTING(lookahead_cycles_per_step)
BENCH_SETTING(lookahead_max_runs)
BENCH_SETTING(lookahead_steps)
BENCH_SETTING(lookahead_lateral_only)
BENCH_SETTING(lookahead_tolerance)
#undef BENCH_SETTING

bool set_setting(GeneratorSettings& s, const std::string& name, double v) {
#define TRY(field) \
  if (name == #field) return set_##field(s, v, 0);
  TRY(control_period) TRY(collision_avoidance) TRY(joint_limits) TRY(minkowski_planner) TRY(landing_modification)
  TRY(soft_waist_height) TRY(safety_distance) TRY(interaction_distance) TRY(damping) TRY(foot_margin)
  TRY(landing_tolerance) TRY(reach_deadband) TRY(swing_offset_ratio) TRY(freeze_window_ratio)
  TRY(com_feedback) TRY(landing_prediction) TRY(lookahead_cycles_per_step) TRY(lookahead_max_runs)
  TRY(lookahead_steps) TRY(lookahead_lateral_only) TRY(lookahead_tolerance)
#undef TRY
  return false;
}


// ---- scenario files ----------------------------------------------------------------------------
struct EventSpec {
  double time = 0.0;
  int step = 0;
  Pose2 pose;
};

struct ScenarioSpec {
  std::string name, file;
  bool expect_failure = false, replay = false;
  RobotConfig robot;
  GeneratorSettings settings;
  Pose2 start[2];
  double initial_ds = 1.0, final_ds = 1.0;
  std::vector<Footstep> footsteps;
  std::vector<EventSpec> events;
};

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "bench_pattern_generator: %s\n", what.c_str());
  std::exit(2);
}

Side side_of(const std::string& s, const std::string& where) {
  if (s == "left") return Side::Left;
  if (s == "right") return Side::Right;
  fail(where + ": side must be left or right, got '" + s + "'");
}

std::string rest_of(std::istringstream& in) {
  std::string r;
  std::getline(in, r);
  const auto a = r.find_first_not_of(" \t");
  return a == std::string::npos ? std::string() : r.substr(a);
}

// One record per line, fields separated by blanks ('#' starts a comment line):
//   name <text> | expect_failure 0|1 | replay 0|1
//   robot_name <text> | urdf_path <path> | root_link <link>
//   leg_joints left|right <6 joints> | sole_frame left|right <frame> | locked_joint <joint> <value>
//   sole_point <x> <y> | sphere <name> <link> <cx> <cy> <cz> <radius> | pair <sphere> <sphere>
//   sole_point_of left|right <x> <y> | sole_offset left|right <parent> <x> <y> <z> <r> <p> <y>
//   joint_limit <joint> lower|upper|velocity <value> | zmp_point sole_centre|sole_frame|custom [lx ly rx ry]
//   half_sitting <12 values>
//   setting <GeneratorSettings field> <value>
//   start left|right <x> <y> <yaw> | initial_double_support <s> | final_double_support <s>
//   footstep left|right <x> <y> <yaw> <single_support> <double_support> <step_height>
//   event <time> <step> <x> <y> <yaw>
ScenarioSpec read_scenario(const std::string& path) {
  std::ifstream f(path);
  if (!f) fail("cannot read " + path);
  ScenarioSpec sc;
  sc.file = path;
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    const std::string where = path + ":" + std::to_string(n);
    std::istringstream in(line);
    std::string key;
    if (!(in >> key) || key[0] == '#') continue;
    auto num = [&]() {
      double v;
      if (!(in >> v)) fail(where + ": expected a number after '" + key + "'");
      return v;
    };
    auto word = [&]() {
      std::string w;
      if (!(in >> w)) fail(where + ": expected a word after '" + key + "'");
      return w;
    };
    if (key == "name") sc.name = rest_of(in);
    else if (key == "expect_failure") sc.expect_failure = num() != 0.0;
    else if (key == "replay") sc.replay = num() != 0.0;
    else if (key == "robot_name") sc.robot.name = rest_of(in);
    else if (key == "urdf_path") sc.robot.urdf_path = rest_of(in);
    else if (key == "root_link") sc.robot.root_link = word();
    else if (key == "leg_joints") {
      const Side s = side_of(word(), where);
      std::string j;
      while (in >> j) sc.robot.leg_joints[index(s)].push_back(j);
    } else if (key == "sole_frame") {
      const Side s = side_of(word(), where);
      sc.robot.sole_frames[index(s)] = word();
    } else if (key == "locked_joint") {
      const std::string j = word();
      sc.robot.locked_joints[j] = num();
    } else if (key == "sole_point") {
      const double x = num();
      sc.robot.sole_polygon.emplace_back(x, num());
    } else if (key == "sole_point_of") {  // a foot's own outline
      const Side s = side_of(word(), where);
      const double x = num();
      sc.robot.sole_polygons[index(s)].emplace_back(x, num());
    } else if (key == "sole_offset") {  // a sole frame added by the config
      const Side s = side_of(word(), where);
      SoleOffset& o = sc.robot.sole_offsets[index(s)];
      o.parent_link = word();
      for (int k = 0; k < 3; ++k) o.xyz[k] = num();
      for (int k = 0; k < 3; ++k) o.rpy[k] = num();
    } else if (key == "joint_limit") {  // joint_limit <joint> lower|upper|velocity <value>
      const std::string j = word(), field = word();
      JointLimitOverride& o = sc.robot.joint_limits[j];
      (field == "lower" ? o.lower : field == "upper" ? o.upper : o.velocity) = num();
    } else if (key == "zmp_point") {  // zmp_point sole_centre|sole_frame | zmp_point custom lx ly rx ry
      const std::string m = word();
      if (m == "sole_frame") {
        sc.robot.zmp_point = ZmpPoint::SoleFrame;
      } else if (m == "custom") {
        sc.robot.zmp_point = ZmpPoint::Custom;
        for (int k = 0; k < 2; ++k) {
          const double x = num();
          sc.robot.zmp_points[k] = Eigen::Vector2d(x, num());
        }
      } else {
        sc.robot.zmp_point = ZmpPoint::SoleCentre;
      }
    } else if (key == "sphere") {
      CollisionSphere s;
      s.name = word();
      s.link = word();
      for (int k = 0; k < 3; ++k) s.center[k] = num();
      s.radius = num();
      sc.robot.collision_spheres.push_back(s);
    } else if (key == "pair") {
      const std::string a = word();
      sc.robot.collision_pairs.emplace_back(a, word());
    } else if (key == "half_sitting") {
      std::vector<double> v;
      double x;
      while (in >> x) v.push_back(x);
      sc.robot.half_sitting = Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
    } else if (key == "setting") {
      const std::string field = word();
      const double v = num();
      if (!set_setting(sc.settings, field, v))
        std::fprintf(stderr, "bench_pattern_generator: %s: setting '%s' unknown to this build (default kept)\n",
                     where.c_str(), field.c_str());
    } else if (key == "start") {
      const Side s = side_of(word(), where);
      Pose2& p = sc.start[index(s)];
      p.x = num();
      p.y = num();
      p.yaw = num();
    } else if (key == "initial_double_support") sc.initial_ds = num();
    else if (key == "final_double_support") sc.final_ds = num();
    else if (key == "footstep") {
      Footstep fs;
      fs.side = side_of(word(), where);
      fs.pose.x = num();
      fs.pose.y = num();
      fs.pose.yaw = num();
      fs.single_support = num();
      fs.double_support = num();
      fs.step_height = num();
      sc.footsteps.push_back(fs);
    } else if (key == "event") {
      EventSpec e;
      e.time = num();
      e.step = static_cast<int>(num());
      e.pose.x = num();
      e.pose.y = num();
      e.pose.yaw = num();
      sc.events.push_back(e);
    } else {
      fail(where + ": unknown record '" + key + "'");
    }
  }
  std::stable_sort(sc.events.begin(), sc.events.end(),
                   [](const EventSpec& a, const EventSpec& b) { return a.time < b.time; });
  if (sc.name.empty()) sc.name = path;
  return sc;
}

// The core alone: the in-process verdict (GeneratorSettings::checks, WalkChecks, about 2 us a
// cycle, docs/verdict.md) is off unless LEGMOTION_BENCH_CHECKS=1.
template <typename T>
auto set_checks(T& s, bool on, int) -> decltype(s.checks, void()) {
  s.checks = on;
}
template <typename T>
void set_checks(T&, bool, long) {}

PatternGenerator make_generator(const ScenarioSpec& sc) {
  GeneratorSettings settings = sc.settings;
  const char* with_checks = std::getenv("LEGMOTION_BENCH_CHECKS");
  set_checks(settings, with_checks != nullptr && std::string(with_checks) == "1", 0);
  PatternGenerator g(sc.robot, settings, sc.start[0], sc.start[1], sc.initial_ds, sc.final_ds);
  for (const Footstep& f : sc.footsteps) g.add_footstep(f);
  return g;
}

// ---- statistics --------------------------------------------------------------------------------
struct Stats {
  double median = 0, p99 = 0, p999 = 0, max = 0, mean = 0;
  std::size_t n = 0;
};

Stats stats(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto rank = [&](double p) {  // nearest rank
    const std::size_t r = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, r == 0 ? 0 : r - 1)];
  };
  s.median = rank(0.5);
  s.p99 = rank(0.99);
  s.p999 = rank(0.999);
  s.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

std::string json(const Stats& s) {
  char b[256];
  std::snprintf(b, sizeof b, "{\"median\": %.4f, \"p99\": %.4f, \"p999\": %.4f, \"max\": %.4f, \"mean\": %.4f, \"n\": %zu}",
                s.median, s.p99, s.p999, s.max, s.mean, s.n);
  return b;
}

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') { o += "\\n"; continue; }
    o += c;
  }
  return o + "\"";
}

// ---- per-cycle samples of walks ----------------------------------------------------------------
constexpr int kStages = 8;  // external, total, cog, swing, kinematics, qp, landing, lookahead
const char* kStageNames[kStages] = {"external", "total", "cog", "swing", "kinematics", "qp", "landing", "lookahead"};

struct Samples {
  std::vector<double> v[kStages];
  std::vector<long> cycle;  // index of the cycle in its walk
  std::vector<int> shadow;  // shadow cycles of the landing look-ahead in that cycle
  void reserve(std::size_t n) {
    for (auto& x : v) x.reserve(n);
    cycle.reserve(n);
    shadow.reserve(n);
  }
  void append(const Samples& o) {
    for (int i = 0; i < kStages; ++i) v[i].insert(v[i].end(), o.v[i].begin(), o.v[i].end());
    cycle.insert(cycle.end(), o.cycle.begin(), o.cycle.end());
    shadow.insert(shadow.end(), o.shadow.begin(), o.shadow.end());
  }
  /// Samples of stage i from the cycles that ran the look-ahead.
  std::vector<double> lookahead_cycles(int i) const {
    std::vector<double> out;
    for (std::size_t k = 0; k < cycle.size(); ++k)
      if (shadow[k] > 0) out.push_back(v[i][k]);
    return out;
  }
  /// Samples of stage i from the cycles at index >= first of each walk.
  std::vector<double> from_cycle(int i, long first) const {
    std::vector<double> out;
    for (std::size_t k = 0; k < cycle.size(); ++k)
      if (cycle[k] >= first) out.push_back(v[i][k]);
    return out;
  }
};

/// One cycle of the replayed problem, in the support-sole frame of that cycle.
struct ReplayCycle {
  Side support = Side::Left;
  bool relaxed = false;
  double phase = 0.0;
  Vector12 q = Vector12::Zero();
  Eigen::Isometry3d support_world = Eigen::Isometry3d::Identity();
  // World quantities of the walk, turned into references by finish_recording().
  Eigen::Vector3d waist_ref_world = Eigen::Vector3d::Zero(), swing_ref_world = Eigen::Vector3d::Zero();
  double waist_yaw = 0.0, swing_yaw = 0.0;
  TaskReference waist, swing;
  Vector12 walk_qdot = Vector12::Zero();  // what the generator commanded in this cycle
};

double yaw_of(const Eigen::Isometry3d& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

struct WalkResult {
  bool success = false;
  std::string failure;
  int steps_completed = 0;
  long cycles = 0;
  long allocations = 0;        // inside step(), all cycles
  long allocations_late = 0;   // inside step(), after the first 20 cycles
  long event_allocations = 0;  // inside change_footstep()
  int qp_variables = 0, qp_equalities = 0, qp_inequalities = 0;
};

/// Runs a walk as bench/bench.py's Python loop (and legmotion.run) does: the scenario's events are
/// applied before the cycle whose output time first reaches them.
WalkResult walk(const ScenarioSpec& sc, Samples* samples, std::vector<ReplayCycle>* record) {
  PatternGenerator g = make_generator(sc);
  WalkResult w;
  w.qp_variables = g.qp_variables();
  w.qp_equalities = g.qp_equalities();
  w.qp_inequalities = g.qp_inequalities();
  const double dt = sc.settings.control_period;
  const long max_cycles = static_cast<long>(std::ceil((g.plan().end_time() + 10.0) / dt));
  if (samples) samples->reserve(samples->v[0].size() + static_cast<std::size_t>(max_cycles));
  if (record) record->reserve(static_cast<std::size_t>(max_cycles));
  std::size_t next_event = 0;
  long k = 0;
  while (!g.finished() && g.failure().empty() && k < max_cycles) {
    const double t_next = static_cast<double>(k + 1) * dt;
    while (next_event < sc.events.size() && sc.events[next_event].time <= t_next + 1e-9) {
      const EventSpec& e = sc.events[next_event++];
      legmotion::testing::start_counting_allocations();
      g.change_footstep(static_cast<std::size_t>(e.step), e.pose);
      w.event_allocations += counted_allocations();
    }
    ReplayCycle rc;
    if (record) {
      const CycleOutput& o = g.output();
      rc.support = o.support;
      rc.support_world = o.sole[index(o.support)];
      rc.q = o.q;
      const PhaseInfo mid = g.plan().phase_at(g.time() + 0.5 * dt);
      rc.relaxed = mid.single();
      if (rc.relaxed) {
        const std::size_t i = static_cast<std::size_t>(mid.step);
        rc.phase = std::clamp((g.time() + dt - g.plan().step_start(i)) / g.plan()[i].single_support, 0.0, 1.0);
      }
    }
    legmotion::testing::start_counting_allocations();
    const auto t0 = Clock::now();
    const CycleOutput& o = g.step();
    const auto t1 = Clock::now();
    const long a = counted_allocations();
    w.allocations += a;
    if (k >= 20) w.allocations_late += a;
    if (samples) {
      samples->v[0].push_back(us(t0, t1));
      samples->v[1].push_back(o.time_us.total);
      samples->v[2].push_back(o.time_us.cog);
      samples->v[3].push_back(o.time_us.swing);
      samples->v[4].push_back(o.time_us.kinematics);
      samples->v[5].push_back(o.time_us.qp);
      samples->v[6].push_back(o.time_us.landing);
      samples->v[7].push_back(o.time_us.lookahead);
      samples->cycle.push_back(k);
      samples->shadow.push_back(o.lookahead.shadow_cycles);
    }
    if (record) {
      rc.waist_ref_world = o.waist_reference;
      rc.swing_ref_world = o.swing_reference;
      rc.waist_yaw = yaw_of(o.waist);
      rc.swing_yaw = yaw_of(o.sole[index(other(rc.support))]);
      rc.walk_qdot = o.qdot;
      record->push_back(rc);
    }
    ++k;
  }
  w.cycles = k;
  w.success = g.finished() && g.failure().empty();
  w.failure = g.failure();
  if (!g.finished() && w.failure.empty()) w.failure = "did not finish within the cycle budget";
  w.steps_completed = g.steps_completed();
  return w;
}

/// Batch throughput: the whole walk as fast as possible [cycles, seconds].
std::pair<long, double> batch(const ScenarioSpec& sc) {
  PatternGenerator g = make_generator(sc);
  const double dt = sc.settings.control_period;
  const long max_cycles = static_cast<long>(std::ceil((g.plan().end_time() + 10.0) / dt));
  std::size_t next_event = 0;
  long k = 0;
  const auto t0 = Clock::now();
  while (!g.finished() && g.failure().empty() && k < max_cycles) {
    const double t_next = static_cast<double>(k + 1) * dt;
    while (next_event < sc.events.size() && sc.events[next_event].time <= t_next + 1e-9) {
      const EventSpec& e = sc.events[next_event++];
      g.change_footstep(static_cast<std::size_t>(e.step), e.pose);
    }
    g.step();
    ++k;
  }
  const auto t1 = Clock::now();
  return {k, std::chrono::duration<double>(t1 - t0).count()};
}

// ---- the recorded problems ----------------------------------------------------------------------
/// References of cycle k in its support frame: positions from the generator's references of that
/// cycle (waist from the COG generator, swing sole from the swing-leg generator or the standing
/// sole), yaw from the posture the cycle reached, feed-forward velocities by central differences
/// within one support phase (zero for a standing sole, as the generator does).
void finish_recording(std::vector<ReplayCycle>& rec, double dt) {
  const std::size_t n = rec.size();
  auto same = [&](std::size_t a, std::size_t b) { return rec[a].support == rec[b].support; };
  for (std::size_t k = 0; k < n; ++k) {
    const bool prev = k > 0 && same(k - 1, k), next = k + 1 < n && same(k, k + 1);
    const std::size_t a = prev ? k - 1 : k, b = next ? k + 1 : k;
    const double span = static_cast<double>(b - a) * dt;
    Eigen::Vector3d vw = Eigen::Vector3d::Zero(), vs = Eigen::Vector3d::Zero();
    double ww = 0.0, ws = 0.0;
    if (span > 0.0) {
      vw = (rec[b].waist_ref_world - rec[a].waist_ref_world) / span;
      vs = (rec[b].swing_ref_world - rec[a].swing_ref_world) / span;
      ww = wrap_angle(rec[b].waist_yaw - rec[a].waist_yaw) / span;
      ws = wrap_angle(rec[b].swing_yaw - rec[a].swing_yaw) / span;
    }
    ReplayCycle& c = rec[k];
    if (!c.relaxed) {
      vs.setZero();
      ws = 0.0;
    }
    const Eigen::Matrix3d Rt = c.support_world.linear().transpose();
    const Eigen::Vector3d ps = c.support_world.translation();
    auto ref = [&](const Eigen::Vector3d& p, double yaw, const Eigen::Vector3d& v, double yaw_rate) {
      TaskReference r;
      r.pose.linear() = Rt * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      r.pose.translation() = Rt * (p - ps);
      r.velocity.head<3>() = Rt * v;
      r.velocity.tail<3>() = Rt * Eigen::Vector3d(0.0, 0.0, yaw_rate);
      return r;
    };
    c.waist = ref(c.waist_ref_world, c.waist_yaw, vw, ww);
    c.swing = ref(c.swing_ref_world, c.swing_yaw, vs, ws);
  }
}

void write_row(std::FILE* f, const Eigen::Ref<const Eigen::VectorXd>& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) std::fprintf(f, " %.17g", v[i]);
}

struct ReplayResult {
  std::string scenario;
  long cycles = 0;
  int passes = 0;
  Stats kin, qp, total, repeat, prox, prox_cycle, prox_warm, prox_warm_cycle;
  int status[4] = {0, 0, 0, 0};
  long repeat_cycle = -1;
  int iterations_median = 0, iterations_max = 0;
  double max_walk_diff = 0.0;  // |qdot replay - qdot walk|_inf: how close the replay is to the walk
  bool have_prox = false;
  int prox_solved = 0, prox_warm_solved = 0, compared = 0;
  double prox_max_diff = 0.0, prox_warm_max_diff = 0.0;
};

ReplayResult replay(const ScenarioSpec& sc, std::vector<ReplayCycle>& rec, int passes, const std::string& out_path) {
  ReplayResult R;
  R.scenario = sc.name;
  R.cycles = static_cast<long>(rec.size());
  R.passes = passes;
  const RobotModel model(sc.robot);
  const LegQpSettings qs = sc.settings.qp_settings();
  LegQp qp(model, qs);
  LegKinematics kin;
  kin.resize(model.n_spheres());
  const std::size_t n = rec.size();
  std::vector<double> t_kin, t_qp, t_tot;
  t_kin.reserve(n * passes);
  t_qp.reserve(n * passes);
  t_tot.reserve(n * passes);
  std::vector<Eigen::VectorXd> solution(n);
  std::vector<int> status(n), iterations(n);
  pause_bench();
  for (int pass = 0; pass < passes; ++pass) {
    for (std::size_t k = 0; k < n; ++k) {
      const ReplayCycle& c = rec[k];
      LegQpInput in;
      in.kinematics = &kin;
      in.q = c.q;
      in.waist = c.waist;
      in.swing_sole = c.swing;
      in.swing_relaxed = c.relaxed;
      in.single_support_phase = c.phase;
      const auto t0 = Clock::now();
      model.compute(c.q, c.support, kin);
      const auto t1 = Clock::now();
      const LegQpResult& r = qp.solve(in);
      const auto t2 = Clock::now();
      t_kin.push_back(us(t0, t1));
      t_qp.push_back(us(t1, t2));
      t_tot.push_back(us(t0, t2));
      if (pass == 0) {
        solution[k] = qp.solution();
        status[k] = static_cast<int>(r.status);
        iterations[k] = r.iterations;
        ++R.status[static_cast<int>(r.status)];
        R.max_walk_diff = std::max(R.max_walk_diff, (r.qdot - c.walk_qdot).lpNorm<Eigen::Infinity>());
      }
    }
  }
  R.kin = stats(t_kin);
  R.qp = stats(t_qp);
  R.total = stats(t_tot);
  // Noise floor: one cycle (of median cost in the first pass) repeated. The work is identical
  // every time, so the spread of these times is the machine's, not the algorithm's.
  {
    std::vector<std::pair<double, std::size_t>> first;
    for (std::size_t k = 0; k < n; ++k) first.emplace_back(t_tot[k], k);
    std::nth_element(first.begin(), first.begin() + n / 2, first.end());
    const std::size_t k = first[n / 2].second;
    R.repeat_cycle = static_cast<long>(k);
    const ReplayCycle& c = rec[k];
    LegQpInput in;
    in.kinematics = &kin;
    in.q = c.q;
    in.waist = c.waist;
    in.swing_sole = c.swing;
    in.swing_relaxed = c.relaxed;
    in.single_support_phase = c.phase;
    std::vector<double> t_rep;
    const int repeats = 4000 * passes;
    pause_bench();
    t_rep.reserve(repeats);
    for (int i = 0; i < repeats; ++i) {
      const auto t0 = Clock::now();
      model.compute(c.q, c.support, kin);
      qp.solve(in);
      const auto t1 = Clock::now();
      t_rep.push_back(us(t0, t1));
    }
    R.repeat = stats(t_rep);
  }
  std::vector<int> it = iterations;
  std::sort(it.begin(), it.end());
  if (!it.empty()) {
    R.iterations_median = it[it.size() / 2];
    R.iterations_max = it.back();
  }

  std::FILE* f = std::fopen(out_path.c_str(), "w");
  if (!f) fail("cannot write " + out_path);
  std::fprintf(f, "# %s: per-cycle problems of the walk, support-sole frame (bench/bench_pattern_generator.cpp)\n",
               sc.name.c_str());
  std::fprintf(f, "# columns: support(0 left, 1 right) relaxed phase q[12] waist_p[3] waist_R[9 row-major] "
                  "waist_v[6] swing_p[3] swing_R[9] swing_v[6] status(0 ok) x[%d]\n", qp.n_variables());
  for (std::size_t k = 0; k < n; ++k) {
    const ReplayCycle& c = rec[k];
    std::fprintf(f, "%d %d %.17g", index(c.support), c.relaxed ? 1 : 0, c.phase);
    write_row(f, c.q);
    for (const TaskReference* t : {&c.waist, &c.swing}) {
      write_row(f, t->pose.translation());
      const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rr = t->pose.linear();
      write_row(f, Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Rr.data()));
      write_row(f, t->velocity);
    }
    std::fprintf(f, " %d", status[k]);
    write_row(f, solution[k]);
    std::fprintf(f, "\n");
  }
  std::fclose(f);

#ifdef LEGMOTION_HAVE_PROXSUITE
  // The same assembled problems with ProxQP dense: init + solve each cycle (cold), and update +
  // solve warm-started from the previous cycle's solution. Unbounded sides at +-1e20 (ProxQP's
  // convention); rows that LegQp keeps inactive have d = -1e30, clamped to -1e20.
  namespace pq = proxsuite::proxqp;
  R.have_prox = true;
  const int nv = qp.n_variables(), neq = qp.n_equalities(), nin = qp.n_inequalities();
  pq::dense::QP<double> cold(nv, neq, nin), warm(nv, neq, nin);
  for (auto* p : {&cold, &warm}) {
    p->settings.eps_abs = 1e-6;
    p->settings.eps_rel = 0.0;
    p->settings.verbose = false;
  }
  warm.settings.initial_guess = pq::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT;
  Eigen::VectorXd lower(nin), upper = Eigen::VectorXd::Constant(nin, 1e20);
  std::vector<double> t_cold, t_cold_cycle, t_warm, t_warm_cycle;
  bool warm_ready = false;
  for (int pass = 0; pass < passes; ++pass) {
    pause_bench();
    for (std::size_t k = 0; k < n; ++k) {
      const ReplayCycle& c = rec[k];
      LegQpInput in;
      in.kinematics = &kin;
      in.q = c.q;
      in.waist = c.waist;
      in.swing_sole = c.swing;
      in.swing_relaxed = c.relaxed;
      in.single_support_phase = c.phase;
      const auto k0 = Clock::now();
      model.compute(c.q, c.support, kin);
      const auto k1 = Clock::now();
      qp.solve(in);  // assembles H, g, A, b, C, d (not timed here)
      lower = qp.d().cwiseMax(-1e20);
      const auto t0 = Clock::now();
      cold.init(qp.H(), qp.g(), qp.A(), qp.b(), qp.C(), lower, upper);
      cold.solve();
      const auto t1 = Clock::now();
      if (!warm_ready) {
        warm.init(qp.H(), qp.g(), qp.A(), qp.b(), qp.C(), lower, upper);
        warm_ready = true;
      } else {
        warm.update(qp.H(), qp.g(), qp.A(), qp.b(), qp.C(), lower, upper);
      }
      warm.solve();
      const auto t2 = Clock::now();
      t_cold.push_back(us(t0, t1));
      t_cold_cycle.push_back(us(k0, k1) + us(t0, t1));
      t_warm.push_back(us(t1, t2));
      t_warm_cycle.push_back(us(k0, k1) + us(t1, t2));
      if (pass == 0) {
        if (cold.results.info.status == pq::QPSolverOutput::PROXQP_SOLVED) ++R.prox_solved;
        if (warm.results.info.status == pq::QPSolverOutput::PROXQP_SOLVED) ++R.prox_warm_solved;
        if (status[k] == static_cast<int>(QpStatus::Ok)) {
          ++R.compared;
          R.prox_max_diff = std::max(R.prox_max_diff, (cold.results.x - solution[k]).lpNorm<Eigen::Infinity>());
          R.prox_warm_max_diff = std::max(R.prox_warm_max_diff, (warm.results.x - solution[k]).lpNorm<Eigen::Infinity>());
        }
      }
    }
  }
  R.prox = stats(t_cold);
  R.prox_cycle = stats(t_cold_cycle);
  R.prox_warm = stats(t_warm);
  R.prox_warm_cycle = stats(t_warm_cycle);
#endif
  return R;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir, dump;
  int passes = 10, batch_passes = 5, replay_passes = 10;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() {
      if (i + 1 >= argc) fail("missing value after " + a);
      return std::string(argv[++i]);
    };
    if (a == "--out") out_dir = value();
    else if (a == "--passes") passes = std::max(1, std::atoi(value().c_str()));
    else if (a == "--batch-passes") batch_passes = std::max(1, std::atoi(value().c_str()));
    else if (a == "--replay-passes") replay_passes = std::max(1, std::atoi(value().c_str()));
    else if (a == "--dump") dump = value();
    else if (a == "-h" || a == "--help") {
      std::printf("usage: bench_pattern_generator --out DIR [--passes N] [--batch-passes N] [--replay-passes N] "
                  "[--dump FILE] SCENARIO.txt...\n--dump: every timed cycle as 'scenario cycle stage times' lines\n");
      return 0;
    } else files.push_back(a);
  }
  if (out_dir.empty() || files.empty()) fail("usage: bench_pattern_generator --out DIR SCENARIO.txt...");

  std::vector<ScenarioSpec> scenarios;
  for (const auto& f : files) scenarios.push_back(read_scenario(f));

  std::ostringstream js;
  js << "{\n  \"passes\": " << passes << ", \"batch_passes\": " << batch_passes << ", \"replay_passes\": " << replay_passes
     << ",\n  \"scenarios\": [\n";
  Samples all;
  std::vector<double> all_best;  // per (walk, cycle): the fastest of the passes
  std::vector<double> all_best_lookahead;  // ... of the cycles that run a look-ahead
  long all_cycles = 0, all_alloc = 0, all_alloc_late = 0, all_late_cycles = 0, all_event_alloc = 0;
  std::vector<double> batch_seconds(static_cast<std::size_t>(batch_passes), 0.0);
  std::vector<long> batch_cycles(static_cast<std::size_t>(batch_passes), 0);
  std::vector<ReplayCycle> record;
  const ScenarioSpec* replay_spec = nullptr;
  std::FILE* dump_file = dump.empty() ? nullptr : std::fopen(dump.c_str(), "w");
  if (!dump.empty() && !dump_file) fail("cannot write " + dump);
  if (dump_file) {
    std::fprintf(dump_file, "# scenario cycle");
    for (int i = 0; i < kStages; ++i) std::fprintf(dump_file, " %s", kStageNames[i]);
    std::fprintf(dump_file, "\n");
  }
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    const ScenarioSpec& sc = scenarios[s];
    Samples mine;
    WalkResult w;
    long alloc = 0, alloc_late = 0, late_cycles = 0, event_alloc = 0, cycles = 0;
    pause_bench();
    for (int p = 0; p < passes; ++p) {
      const bool rec = sc.replay && p == 0 && replay_spec == nullptr;
      w = walk(sc, &mine, rec ? &record : nullptr);
      if (rec) replay_spec = &sc;
      alloc += w.allocations;
      alloc_late += w.allocations_late;
      late_cycles += std::max(0L, w.cycles - 20);
      event_alloc += w.event_allocations;
      cycles += w.cycles;
    }
    if (dump_file) {
      for (std::size_t k = 0; k < mine.cycle.size(); ++k) {
        std::fprintf(dump_file, "%s %ld", sc.name.c_str(), mine.cycle[k]);
        for (int i = 0; i < kStages; ++i) std::fprintf(dump_file, " %.3f", mine.v[i][k]);
        std::fprintf(dump_file, "\n");
      }
    }
    // The walk is deterministic: every pass runs the same cycles. The fastest pass of each cycle
    // filters out interference from the rest of the machine, leaving the cost of the cycle itself.
    std::vector<double> best;
    std::vector<char> runs_lookahead;
    for (std::size_t k = 0; k < mine.cycle.size(); ++k) {
      const std::size_t c = static_cast<std::size_t>(mine.cycle[k]);
      if (c >= best.size()) {
        best.resize(c + 1, std::numeric_limits<double>::infinity());
        runs_lookahead.resize(c + 1, 0);
      }
      best[c] = std::min(best[c], mine.v[1][k]);
      if (mine.shadow[k] > 0) runs_lookahead[c] = 1;
    }
    std::vector<double> best_lookahead;  // the fastest pass of the cycles that run a look-ahead
    for (std::size_t c = 0; c < best.size(); ++c)
      if (runs_lookahead[c]) best_lookahead.push_back(best[c]);
    std::vector<double> rates;
    pause_bench();
    for (int p = 0; p < batch_passes; ++p) {
      const auto b = batch(sc);
      rates.push_back(static_cast<double>(b.first) / b.second);
      if (!sc.expect_failure) {
        batch_seconds[static_cast<std::size_t>(p)] += b.second;
        batch_cycles[static_cast<std::size_t>(p)] += b.first;
      }
    }
    std::sort(rates.begin(), rates.end());
    if (!sc.expect_failure) {
      all.append(mine);
      all_best.insert(all_best.end(), best.begin(), best.end());
      all_best_lookahead.insert(all_best_lookahead.end(), best_lookahead.begin(), best_lookahead.end());
      all_cycles += cycles;
      all_alloc += alloc;
      all_alloc_late += alloc_late;
      all_late_cycles += late_cycles;
      all_event_alloc += event_alloc;
    }
    js << "    {\"name\": " << quoted(sc.name) << ", \"file\": " << quoted(sc.file)
       << ", \"expect_failure\": " << (sc.expect_failure ? "true" : "false") << ", \"success\": "
       << (w.success ? "true" : "false") << ", \"failure\": " << quoted(w.failure)
       << ", \"steps_completed\": " << w.steps_completed << ", \"cycles_per_walk\": " << w.cycles
       << ", \"cycles_measured\": " << cycles << ",\n     \"qp\": {\"variables\": " << w.qp_variables
       << ", \"equalities\": " << w.qp_equalities << ", \"inequalities\": " << w.qp_inequalities << "},\n"
       << "     \"allocations\": " << alloc << ", \"allocations_after_20_cycles\": " << alloc_late
       << ", \"event_allocations\": " << event_alloc << ",\n     \"cycles_per_s\": " << rates[rates.size() / 2]
       << ",\n     \"total_us_fastest_pass\": " << json(stats(best))
       << ",\n     \"lookahead_cycles_per_walk\": " << best_lookahead.size()
       << ",\n     \"total_us_fastest_pass_lookahead_cycles\": " << json(stats(best_lookahead))
       << ",\n     \"lookahead_us_lookahead_cycles\": " << json(stats(mine.lookahead_cycles(7)))
       << ",\n     \"stages_us\": {";
    for (int i = 0; i < kStages; ++i)
      js << (i ? ",\n                   " : "") << "\"" << kStageNames[i] << "\": " << json(stats(mine.v[i]));
    js << "}}" << (s + 1 < scenarios.size() ? "," : "") << "\n";
    const Stats t = stats(mine.v[1]);
    std::fprintf(stderr, "  %-48s %s %5ld cycles/walk  total median %6.2f us  p99.9 %7.2f us  max %8.1f us\n",
                 sc.name.c_str(), w.success ? "ok  " : "FAIL", w.cycles, t.median, t.p999, t.max);
  }
  std::vector<double> agg_rates;
  for (int p = 0; p < batch_passes; ++p)
    agg_rates.push_back(static_cast<double>(batch_cycles[static_cast<std::size_t>(p)]) / batch_seconds[static_cast<std::size_t>(p)]);
  std::sort(agg_rates.begin(), agg_rates.end());
  js << "  ],\n  \"all\": {\"cycles\": " << all_cycles << ", \"cycles_per_s\": " << agg_rates[agg_rates.size() / 2]
     << ", \"cycles_per_s_best\": " << agg_rates.back() << ",\n    \"allocations\": " << all_alloc
     << ", \"allocations_per_cycle\": " << (all_cycles ? static_cast<double>(all_alloc) / all_cycles : 0.0)
     << ", \"allocations_after_20_cycles\": " << all_alloc_late << ", \"cycles_after_20\": " << all_late_cycles
     << ", \"event_allocations\": " << all_event_alloc << ",\n    \"total_us_fastest_pass\": " << json(stats(all_best))
     << ",\n    \"total_us_fastest_pass_lookahead_cycles\": " << json(stats(all_best_lookahead))
     << ",\n    \"lookahead_us_lookahead_cycles\": " << json(stats(all.lookahead_cycles(7)))
     << ",\n    \"stages_us\": {";
  for (int i = 0; i < kStages; ++i)
    js << (i ? ",\n                  " : "") << "\"" << kStageNames[i] << "\": " << json(stats(all.v[i]));
  js << "},\n    \"stages_us_after_20_cycles\": {";
  for (int i = 0; i < kStages; ++i)
    js << (i ? ",\n                  " : "") << "\"" << kStageNames[i] << "\": " << json(stats(all.from_cycle(i, 20)));
  js << "}}";
  if (dump_file) std::fclose(dump_file);

  if (replay_spec) {
    finish_recording(record, replay_spec->settings.control_period);
    const ReplayResult R = replay(*replay_spec, record, replay_passes, out_dir + "/replay.txt");
    js << ",\n  \"replay\": {\"scenario\": " << quoted(R.scenario) << ", \"file\": " << quoted(out_dir + "/replay.txt")
       << ", \"cycles\": " << R.cycles << ", \"passes\": " << R.passes << ",\n    \"status\": {\"ok\": " << R.status[0]
       << ", \"relaxed\": " << R.status[1] << ", \"hold\": " << R.status[2] << ", \"invalid\": " << R.status[3]
       << "}, \"iterations_median\": " << R.iterations_median << ", \"iterations_max\": " << R.iterations_max
       << ", \"max_qdot_diff_to_walk\": " << R.max_walk_diff << ",\n    \"kinematics_us\": " << json(R.kin)
       << ",\n    \"qp_us\": " << json(R.qp) << ",\n    \"cycle_us\": " << json(R.total)
       << ",\n    \"repeat_one_cycle\": {\"cycle\": " << R.repeat_cycle << ", \"cycle_us\": " << json(R.repeat) << "}";
    if (R.have_prox) {
      js << ",\n    \"proxsuite\": {\"qp_us\": " << json(R.prox) << ",\n      \"cycle_us\": " << json(R.prox_cycle)
         << ",\n      \"solved\": " << R.prox_solved << ", \"compared\": " << R.compared
         << ", \"max_x_diff\": " << R.prox_max_diff << "},\n    \"proxsuite_warm\": {\"qp_us\": " << json(R.prox_warm)
         << ",\n      \"cycle_us\": " << json(R.prox_warm_cycle) << ",\n      \"solved\": " << R.prox_warm_solved
         << ", \"compared\": " << R.compared << ", \"max_x_diff\": " << R.prox_warm_max_diff << "}";
    }
    js << "}";
    std::fprintf(stderr, "  replay of %s: %ld cycles, kinematics + LegQp::solve median %.2f us\n", R.scenario.c_str(),
                 R.cycles, R.total.median);
  }
  js << "\n}\n";
  const std::string path = out_dir + "/cpp.json";
  std::ofstream o(path);
  if (!o) fail("cannot write " + path);
  o << js.str();
  return 0;
}
