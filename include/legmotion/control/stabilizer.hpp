// A walking stabilizer acting through the correction interface (docs/stabilizer.md): DCM feedback
// gives a desired ZMP inside the support polygon, the desired ZMP is distributed over the feet,
// and admittance at each foot (ankle tilt from the CoP error, sole height from the normal force
// error) realizes it. The law is lipm_walking_controller's (Caron et al. 2019, "Stair climbing
// stabilization of the HRP-4 humanoid robot using whole-body admittance control"), whose foot
// damping is Kajita et al. 2010 ("Biped walking stabilization based on linear inverted pendulum
// tracking", Eq. 14-17) as in hrpsys-base's Stabilizer.
//
// Per cycle, for the cycle being commanded (its support S and phase), with omega = sqrt(g / z_c):
//
//   COM (encoders + IMU)  c = p_S + R_d R_S c_S(q_meas)                  c_S: kinematics in S
//                         R_d: the tilt taking the kinematic waist orientation R_S R_ws(q_meas)
//                         to the IMU estimate (roll and pitch only)
//                         c' = d/dt (R_S c_S(q_meas)) (low-passed) + w_xy x (c - p_S)  (gyro)
//   reference             c_ref = p_S + R_S c_S(q_ref): the same kinematics at the generator's q
//   DCM                   xi = c + c'/omega,  e = xi - xi_ref                                   (1)
//   desired ZMP           p_d = zmp_ref + (1 + k_p/omega) e + (k_i/omega) E[e] + (k_d/omega) e'   (2)
//                         e' = omega (e - (p - zmp_ref)), p the F/T ZMP, low-passed
//                         E: exponential moving average over T_i; p_d projected into the support
//                         polygon shrunk by a margin
//   distribution (DS)     p_i* = the point of foot i's (shrunk) sole nearest to p_d,
//                         alpha_L = |p_d - p_R*| / (|p_d - p_L*| + |p_d - p_R*|),
//                         f_i* = alpha_i F (F the measured total normal force)                 (3)
//                         (Kajita 2010 Eq. 4-6; single support: p_S* = p_d, the other foot 0)
//   foot damping          theta_y' =  f_i (p*_x - p_x) / D - theta_y / T                         (4)
//   (CoP admittance)      theta_x' = -f_i (p*_y - p_y) / D - theta_x / T
//                         p: the F/T CoP of foot i (sole frame), f_i its normal force
//                         (Kajita 2010 Eq. 14; a foot off the ground returns to 0 with T_air)
//   force difference      (h_o - h_s)' = -((f_o* - f_s*) - (f_o - f_s)) / D_z, and             (5)
//   (double support)      every h_i' -= h_i / T_z   (Kajita 2010 Eq. 16-17; lipm's DFz)
//   landing admittance    h_o' = max(0, f_o - f_dead) / D_l - h_o / T_air  while the other foot
//   (single support)      should be in the air: an early touch-down yields instead of loading;
//                         once its F/T sees contact the sole holds the height where it touched
//                         (h_o >= z_touch - z_ref) until the planned landing
//
// The corrections are kept per physical foot (height h_i and tilt theta_i relative to the body),
// so that they stay continuous when the generator's frame moves to the other sole:
//   waist_offset.z = -h_S,  other_sole_offset.z = h_o - h_S,  support_tilt = theta_S,
//   other_sole_tilt = theta_o.
// Allocation-free; each stage can be switched off (its settings flag).
#pragma once

#include <Eigen/Core>

#include "legmotion/control/controller.hpp"
#include "legmotion/geometry/convex_polygon.hpp"
#include "legmotion/model/leg_kinematics.hpp"

namespace legmotion {

class PatternGenerator;
class RobotModel;

struct StabilizerSettings {
  double gravity = 9.81;          ///< [m/s^2]
  /// z_c [m]: the COM height of the LIPM; 0 takes the generator's COG height at construction.
  double com_height = 0.0;
  // ---- (1)-(2) DCM feedback
  bool dcm_feedback = true;       ///< off: p_d = zmp_ref
  double dcm_gain = 3.0;          ///< k_p [1/s] (lipm_walking_controller, HRP-2Kai: 3)
  /// k_i [1/s] on the moving average. lipm_walking_controller uses 20 on HRP-2Kai; here 0: with
  /// the F/T loop of this simulation, 20 raised the error on deeply_cross_legged from 4.3 to 12 cm
  /// RMS (docs/stabilizer.md).
  double dcm_integral_gain = 0.0;
  double dcm_integral_time = 10.0;    ///< T_i [s] of that average (lipm_walking_controller: 10 s)
  /// k_d [-] (HRP-2Kai: 0.5); here 0: the measured-ZMP term of e' carries the landing impacts
  /// into p_d (straight walking 2.9 -> 3.9 cm RMS with 0.5, docs/stabilizer.md).
  double dcm_derivative_gain = 0.0;
  double com_velocity_cutoff = 20.0;  ///< [Hz] first-order low-pass of the kinematic COM velocity
  double polygon_margin = 0.01;   ///< [m] p_d and p_i* stay this far inside the soles
  // ---- (3) distribution and (4) foot damping
  bool distribution = true;       ///< off: in double support both feet aim at p_d, f_i* = F / 2
  bool foot_damping = true;
  /// Foot damping also on a foot the F/T sensor sees in contact before its planned landing
  /// (an early touch-down), not only on the feet the plan puts on the ground.
  bool contact_damping = false;
  double cop_damping = 3000.0;    ///< D [N m s/rad] (docs/stabilizer.md: scaled to the ankle and contact stiffness)
  double tilt_time_constant = 1.0;  ///< T [s]
  double max_tilt = 0.05;         ///< [rad]
  double min_force = 30.0;        ///< [N] below this a foot's CoP is not used
  // ---- (5) force difference and landing admittance
  bool force_difference = true;
  double force_damping = 6.0e4;   ///< D_z [N s/m] on the height difference
  double height_time_constant = 1.0;  ///< T_z [s]
  /// An early touch-down that holds (landing_hold) also sets the height of the ground under that
  /// sole, to which its h_i returns (instead of 0) until it lifts off again: a sole standing on a
  /// bump keeps its height, and the other sole lands relative to it.
  bool touch_ground_height = false;
  bool landing_admittance = true;
  double landing_damping = 4.0e4;     ///< D_l [N s/m]
  double landing_dead_band = 5.0;     ///< f_dead [N] (10 x the F/T noise)
  double max_height = 0.01;       ///< [m] |h_i|
  /// [m/s] every h_i changes at most this fast: 0.1 mm per 5 ms cycle (a 0.1 mm step of a
  /// sole under the stiff servos and contacts is about 150 N, docs/stabilizer.md)
  double max_height_rate = 0.02;
  /// The swinging sole aims at the stance leg's sag seen by the encoders (the commanded minus
  /// the measured swing sole height in the support frame, low-passed over sag_time_constant):
  /// without it the sole lands 30-50 ms early.
  bool sag_compensation = true;
  /// An early touch-down (the swinging sole's F/T contact before the planned landing) holds the
  /// sole at the height where it touched while its reference comes down, rising at most
  /// max_landing_rate (a 5 mm bump, docs/simulation.md).
  bool landing_hold = true;
  double max_landing_rate = 0.1;  ///< [m/s]
  /// [m] only a touch-down with the reference still this high above the ground holds (the
  /// ordinary touch-down comes 0.2-0.6 mm early, docs/stabilizer.md)
  double landing_hold_height = 0.002;
  double sag_time_constant = 0.1;  ///< [s]
  /// The admittance gains D, D_z, D_l are those of a robot whose stance leg yields
  /// reference_compliance under its load (the sag the encoders see per newton of stance force).
  /// A leg measurably softer (softer servos) closes the same loops slower (bandwidth K/D): the
  /// gains are scaled by reference_compliance / the compliance measured in single support
  /// (low-passed over compliance_time_constant), clamped to [min_gain_scale, max_gain_scale].
  bool compliance_scaling = true;
  /// [m/N] hrp2like in this simulation (kp 1e5 N m/rad): 0.20 mm of waist sag over the stance sole per kN, measured
  /// (docs/stabilizer.md)
  double reference_compliance = 2.0e-7;
  double compliance_time_constant = 0.3;  ///< [s]
  double min_gain_scale = 0.2;
  double max_gain_scale = 1.5;
  double air_time_constant = 0.05;  ///< T_air [s]: a foot in the air returns to the reference
  void validate() const;
};

/// What the stabilizer computed in the last cycle (logs and tests).
struct StabilizerState {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       ///< estimated COM, world [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_reference = Eigen::Vector3d::Zero();
  Eigen::Vector2d dcm_error = Eigen::Vector2d::Zero();  ///< e of (1) [m]
  Eigen::Vector2d dcm_average_error = Eigen::Vector2d::Zero();
  Eigen::Vector2d desired_zmp = Eigen::Vector2d::Zero();  ///< p_d, world [m]
  Eigen::Vector2d cop_target[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};  ///< p_i*, sole frames
  double force_target[2] = {0.0, 0.0};  ///< f_i* [N]
  Eigen::Vector2d tilt[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};  ///< theta_i (roll, pitch) [rad]
  double height[2] = {0.0, 0.0};  ///< h_i [m]
  double sag = 0.0;               ///< the stance leg's sag (encoders) [m]
  /// the height of the ground under each sole [m], from an early touch-down (0 otherwise)
  double ground_height[2] = {0.0, 0.0};
  double compliance = 0.0;        ///< the stance leg's sag per newton, measured [m/N]
  double gain_scale = 1.0;        ///< the admittance gains' scale (compliance_scaling)
  Side support = Side::Left;      ///< of the commanded cycle
  bool double_support = true;
};

class Stabilizer final : public Controller {
 public:
  /// `generator` must outlive the stabilizer (its model, control period and sole polygons).
  explicit Stabilizer(const PatternGenerator& generator, const StabilizerSettings& settings = {});
  ~Stabilizer() override;
  void compute(const ControllerInput& in, GeneratorCorrections& out) override;
  const char* name() const override { return "stabilizer"; }
  const StabilizerState& state() const { return state_; }
  const StabilizerSettings& settings() const { return settings_; }

 private:
  const PatternGenerator& generator_;
  const RobotModel& model_;
  StabilizerSettings settings_;
  double dt_, omega_;
  ConvexPolygon sole_[2];
  LegKinematics kin_;
  StabilizerState state_;
  bool started_ = false;
  Eigen::Vector3d prev_kin_com_ = Eigen::Vector3d::Zero(), kin_com_velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d prev_ref_com_ = Eigen::Vector3d::Zero();
  Side prev_support_ = Side::Left;
  bool holding_ = false, hold_active_ = false;
  double touch_height_ = 0.0;
  int swing_step_ = -1;
  double kin_meas_swing_z_ = 0.0, kin_cmd_swing_z_ = 0.0;
  Eigen::Vector2d error_rate_ = Eigen::Vector2d::Zero();
};

}  // namespace legmotion
