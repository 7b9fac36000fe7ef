// The documented bounds of every input a user gives (docs/scenario-format.md "Bounds",
// docs/robot-config.md "Refused"): one set of constants, used by the C++ validation
// (FootstepPlan, GeneratorSettings::validate, RobotConfig::validate) and, through the module's
// `bounds` submodule, by the scenario and robot-config loaders (python/legmotion/scenario.py,
// robot_config.py). Within them every number a walk computes and writes stays finite and a
// walk's size stays bounded (issue 11 item 2).
#pragma once

namespace legmotion {
namespace bounds {

// Footsteps and the start stance (world poses).
inline constexpr double kMaxCoordinate = 1e4;    ///< |x|, |y| [m]
inline constexpr double kMaxYawDeg = 360.0;      ///< |yaw| [deg] (scenario key yaw_deg)
inline constexpr double kMaxYaw = 6.283185307179586;  ///< |yaw| [rad]: 2 pi, the same bound
inline constexpr int kMaxFootsteps = 4096;       ///< footsteps of one scenario
inline constexpr double kMinSingleSupport = 0.2;  ///< [s] scenario keys (the API takes any > 0)
inline constexpr double kMaxSingleSupport = 60.0;  ///< [s]
inline constexpr double kMaxPhase = 60.0;        ///< double support, initial and final phases [s]
inline constexpr double kMaxStepHeight = 0.3;    ///< [m]
inline constexpr double kMaxWalk = 3600.0;       ///< start to end of the final double support [s]

// Generator settings.
inline constexpr double kMinControlPeriod = 0.001;  ///< [s]
inline constexpr double kMaxControlPeriod = 0.05;   ///< [s]
inline constexpr double kMaxSafetyDistance = 0.5;   ///< d_s [m]
inline constexpr double kMaxInteractionDistance = 2.0;  ///< d_i [m]
inline constexpr double kMaxDamping = 100.0;        ///< xi [m/s]
inline constexpr double kMaxFootMargin = 0.5;       ///< [m]
inline constexpr double kMaxComFeedback = 2.0;

// Robot configs (in their link or sole frame).
inline constexpr double kMaxLinkOffset = 2.0;   ///< sphere centres and sole offsets [m]
inline constexpr double kMaxRadius = 1.0;       ///< collision sphere radius [m]
inline constexpr double kMaxSoleExtent = 1.0;   ///< sole polygon vertices and ZMP points [m]
inline constexpr double kMinSoleArea = 1e-4;    ///< [m^2] (1 cm^2): a smaller sole cannot carry a robot
inline constexpr double kMaxJointAngle = 6.283185307179586;  ///< joint limits, half-sitting, locked values, rpy [rad]
inline constexpr double kMaxJointSpeed = 100.0;  ///< joint velocity limits [rad/s]

}  // namespace bounds
}  // namespace legmotion
