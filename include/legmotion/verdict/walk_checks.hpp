// The verdict of a walk, computed in-process and cycle by cycle where it can: every invariant that
// shared/tools/check_run.py (the independent checker of a run folder) checks, with its thresholds
// and formulas, so that the online API, the CLI and sweeps share one verdict
// (shared/spec/output-format.md). WalkChecks is fed one CycleOutput per trajectory row, row 0 (the
// initial state) included; PatternGenerator owns one and feeds it (PatternGenerator::checks()).
//
// Kinematics come from the free-flyer whole-body model (model/whole_body.hpp) at the row's world
// waist pose and joint angles, as the checker reloads them from the URDF.
//
// Multi-body ZMP (the thin line of Fig. 16), with the checker's finite differences at the control
// period dt. Row k's configuration q_k = (waist_k, joints_k); for k = 1 .. n-2
//   v_k = difference(q_{k-1}, q_{k+1}) / 2dt,   (c_k, L_k) = centroidal momentum at (q_k, v_k)
// (L about the COM, world axes), then, as numpy.gradient (central inside, one-sided at the ends)
//   c''= gradient(gradient(c)),   L' = gradient(L),
//   p_x = c_x - (m c_z c''_x + L'_y) / (m (g + c''_z)),   p_y = c_y - (m c_z c''_y - L'_x) / (m (g + c''_z))
// (moment balance about the ZMP on the ground z = 0). Inside, c''_k = (c_{k+2} - 2 c_k + c_{k-2}) / 4dt^2:
// row k's ZMP is final once row k+3 is fed (the lag: the cycle that adds row r completes row r-3;
// the last rows are computed with the end formulas and revised as rows arrive). The ZMP error
// |p - zmp_ref| (99.5th percentile, numpy's linear interpolation) and the distance outside the
// support polygon (convex hull of the standing soles) are taken over rows
// 1 + e .. n - 2 - e, e = CheckLimits::zmp_edge_samples.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "legmotion/common.hpp"
#include "legmotion/footstep_plan.hpp"
#include "legmotion/model/robot_config.hpp"
#include "legmotion/model/whole_body.hpp"
#include "legmotion/pattern_generator.hpp"
#include "legmotion/verdict/check_limits.hpp"

namespace legmotion {

/// The `support` column of trajectory.csv: the foot that stays down in a single support, Double
/// otherwise. Its sole is "standing": it must not slide and it spans the support polygon.
enum class SupportLabel : int { Left = 0, Right = 1, Double = 2 };
const char* to_string(SupportLabel s);

/// The label of a row as python/legmotion/run.py writes it: in a single support the foot that does
/// not swing (the other side of the plan's step), Double otherwise.
SupportLabel support_label(const CycleOutput& out, const FootstepPlan& plan);

/// What the checks know after a row was added (WalkChecks::last()).
struct CycleChecks {
  int row = -1;                    ///< index of the row (0: the initial state)
  double t = 0.0;                  ///< [s]
  SupportLabel support = SupportLabel::Double;
  double min_distance = 0.0;       ///< this row's smallest sphere-pair surface distance [m]
  double lowest_corner = 0.0;      ///< this row's lowest sole corner, z [m]
  double slide = 0.0;              ///< largest slide of a standing sole so far [m]
  double joint_limit_violation = 0.0;  ///< this row, beyond the URDF limits [rad]
  double velocity_ratio = 0.0;     ///< max |q_row - q_row-1| / dt / v_max (0 on row 0)
  double kinematic_mismatch = 0.0; ///< this row's reported sole poses vs forward kinematics [m]
  bool landed = false;             ///< this row ends a single support (a touch-down)
  int zmp_row = -1;                ///< the row whose multi-body ZMP this row completed (row - 3), -1 none
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();  ///< its multi-body ZMP [m]
  double zmp_error = 0.0;          ///< |zmp - zmp_ref| of that row [m]
  double zmp_outside = 0.0;        ///< distance outside that row's support polygon (< 0 inside) [m]
};

/// One check: the measured value against its limit.
struct CheckResult {
  std::string name;      ///< the figure's name in check_run.py's JSON line where it has one
  double value = 0.0;
  double limit = 0.0;
  bool passed = true;    ///< the value is within the limit
  bool enforced = true;  ///< counts for the verdict (not with expect_collision: footprint gap, ZMP)
  std::string message;   ///< check_run.py's FAIL text when not passed
};

struct WalkVerdict {
  std::vector<CheckResult> checks;  ///< in check_run.py's order
  bool completed = false;  ///< the walk was not stopped (empty stop reason)
  /// Completed and every enforced check passed; always false with expect_collision.
  bool success = false;
  /// Completed and every enforced check passed (with expect_collision: the legs did collide).
  bool expectation_met = false;
  /// Empty on success; else the stop reason, or the first failed check's message (with
  /// expect_collision and every check as expected: the collision's message).
  std::string failure;
  double min_distance_time = 0.0;   ///< [s]
  double zmp_error_max = 0.0;       ///< over the checked rows [m]
  int zmp_samples = 0;              ///< rows in the ZMP checks

  /// The check named `name`; throws InvalidArgument("name", ...) when there is none.
  const CheckResult& check(const std::string& name) const;
};

class WalkChecks {
 public:
  /// `safety_distance` is d_s [m]; rows and landings are preallocated (more rows allocate).
  WalkChecks(const RobotConfig& robot, double control_period, double safety_distance,
             const CheckLimits& limits = CheckLimits(), std::size_t max_rows = 1 << 15,
             std::size_t max_landings = 4096);
  /// The same, on a whole-body model built beforehand from the same config and shared with other
  /// checks (model/robot_models.hpp: one thread at a time); throws InvalidArgument("model", ...)
  /// when null.
  WalkChecks(const RobotConfig& robot, std::shared_ptr<const WholeBodyModel> model, double control_period,
             double safety_distance, const CheckLimits& limits = CheckLimits(),
             std::size_t max_rows = 1 << 15, std::size_t max_landings = 4096);
  ~WalkChecks();
  WalkChecks(WalkChecks&&) noexcept;
  WalkChecks& operator=(WalkChecks&&) noexcept;

  /// Preallocates for this many rows (never shrinks).
  void reserve(std::size_t rows);
  /// Adds the next row. Allocation-free while rows() < the reserved rows.
  void add(const CycleOutput& out, SupportLabel support);
  void add(const CycleOutput& out, const FootstepPlan& plan) { add(out, support_label(out, plan)); }
  /// Forgets every row.
  void clear();

  std::size_t rows() const { return n_; }
  const CycleChecks& last() const { return last_; }
  /// The multi-body ZMP of every row so far (rows() x 2) [m], trajectory.csv's zmp_x, zmp_y: rows
  /// 1 .. n-2 as check_run.py computes them on these n rows; row 0 and row n-1 (no central
  /// velocity there) repeat their neighbour.
  Eigen::Ref<const Eigen::MatrixX2d> zmp() const { return zmp_.topRows(static_cast<Eigen::Index>(n_)); }
  /// Per row, the signed distance of that multi-body ZMP outside the support polygon [m]
  /// (negative inside: the margin), final for rows up to rows() - 4 (0 after them); the check
  /// zmp_outside_support_max is the largest of 0 and these over rows 1 + e .. n - 2 - e
  /// (e = CheckLimits::zmp_edge_samples). A sweep's zmp_margin (docs/sweeps.md).
  Eigen::Ref<const Eigen::VectorXd> zmp_outside() const { return zmp_outside_.head(static_cast<Eigen::Index>(n_)); }

  /// The checks over the rows so far. `footprints`: every footstep of the walk (as in
  /// footprints.json); `stop_reason`: why the walk stopped, empty when it completed.
  WalkVerdict verdict(const std::vector<RealizedFootstep>& footprints, const std::string& stop_reason = "") const;
  /// The same with other limits (e.g. expect_collision decided later).
  WalkVerdict verdict(const std::vector<RealizedFootstep>& footprints, const std::string& stop_reason,
                      const CheckLimits& limits) const;

  const CheckLimits& limits() const { return limits_; }
  double safety_distance() const { return safety_distance_; }
  double control_period() const { return dt_; }
  const WholeBodyModel& model() const { return *model_; }

 private:
  static constexpr int kRing = 8;  // rows kept for the finite differences (row k needs k-4 .. k+3)
  static constexpr int kMaxVertices = 32;
  struct Outline {
    std::array<Eigen::Vector2d, kMaxVertices> v;
    int n = 0;
  };
  struct RowState {
    Eigen::Isometry3d waist = Eigen::Isometry3d::Identity();
    Vector12 q = Vector12::Zero();
    Eigen::Isometry3d sole[2] = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
    SupportLabel support = SupportLabel::Double;
    Eigen::Vector2d zmp_ref = Eigen::Vector2d::Zero();
    Eigen::Vector3d com = Eigen::Vector3d::Zero();  // of this row (known one row later)
    Eigen::Vector3d ang = Eigen::Vector3d::Zero();  // L about the COM
  };
  struct Landing {
    int row = 0;
    double t = 0.0;
    Side swing = Side::Right;
    Eigen::Isometry3d sole[2];  // both soles at the landing row
  };

  RowState& ring(std::size_t row) { return ring_[row % kRing]; }
  const RowState& ring(std::size_t row) const { return ring_[row % kRing]; }
  // Multi-body ZMP of row `row` computed on rows 0 .. last (numpy.gradient's ends at last - 1).
  Eigen::Vector2d zmp_of_row(std::size_t row, std::size_t last) const;
  double outside_support(std::size_t row, const Eigen::Vector2d& p) const;

  struct SpherePair {
    int a = 0, b = 0;
    double ra = 0.0, rb = 0.0;
  };

  std::shared_ptr<const WholeBodyModel> model_;
  CheckLimits limits_;
  double dt_;
  double safety_distance_;
  Outline outline_[2];
  double mass_;
  std::vector<SpherePair> pairs_;

  std::size_t n_ = 0;
  std::array<RowState, kRing> ring_;
  WholeBodyFrames frames_;
  Eigen::MatrixX2d zmp_;             // every row
  Eigen::VectorXd zmp_error_;        // every row (final rows only)
  Eigen::VectorXd zmp_outside_;      // every row (final rows only)
  std::vector<Landing> landings_;
  CycleChecks last_;

  // Running extremes.
  bool anchored_[2] = {false, false};
  Eigen::Isometry3d anchor_[2];
  double slide_ = 0.0;
  double min_distance_ = 0.0, min_distance_t_ = 0.0;
  double lowest_ = 0.0;
  double joint_violation_ = 0.0;
  double velocity_ratio_ = 0.0;
  double kin_mismatch_ = 0.0;
  unsigned nonfinite_fields_ = 0;  // bit mask of the kinds of field found non-finite
};

}  // namespace legmotion
