// Thresholds of the walk checks (verdict/walk_checks.hpp): the defaults are those of
// shared/tools/check_run.py, the independent checker of a run folder.
#pragma once

namespace legmotion {

struct CheckLimits {
  double joint_position = 1e-6;        ///< [rad] allowed beyond the URDF position limits
  double joint_velocity_ratio = 1.02;  ///< max |dq/dt| / v_max (finite differences of q)
  double distance_tolerance = 1e-3;    ///< [m] legs at least d_s minus this apart
  double slide = 1e-4;                 ///< [m] a standing sole's displacement since it stood (strict <)
  double slide_lever = 0.1;            ///< [m] its rotation counts as slide_lever x angle
  double ground = 1e-3;                ///< [m] every sole corner above -ground (strict >)
  double landing_position = 1e-3;      ///< [m] horizontal distance from the realized footprint
  double landing_height = 1e-3;        ///< [m] |z| of the landed sole
  double landing_angle_deg = 0.5;      ///< [deg] yaw error and tilt of the landed sole
  double kinematic_mismatch = 1e-4;    ///< [m] reported sole poses vs forward kinematics
  double zmp_error = 0.03;             ///< [m] multi-body ZMP vs zmp_ref (check_run.py --zmp-tol)
  double zmp_percentile = 99.5;        ///< percentile of that error that is checked
  double zmp_support_margin = 0.005;   ///< [m] multi-body ZMP outside the support polygon
  /// Samples of the (n - 2) multi-body ZMP samples left out at each end (finite-difference edges);
  /// at least 2, so that every checked sample is final when it is computed.
  int zmp_edge_samples = 3;
  double gravity = 9.81;               ///< [m/s^2]
  /// The conventional baseline (check_run.py --expect-collision): the legs must come closer than
  /// d_s, and the footprint overlap and ZMP checks are not enforced. Such a run is a success of the
  /// experiment (WalkVerdict::expectation_met) when it collides, never a successful walk.
  bool expect_collision = false;

  /// Throws InvalidArgument naming the field (for example "zmp_error").
  void validate() const;
};

}  // namespace legmotion
