// Preview control of the cart-table model (Kajita et al. 2003, after Katayama et al. 1985), the
// core of the COG pattern generator of Fig. 2 (Section II).
//
// Cart-table model, per horizontal axis, state x = [c, c', c''], input u = c''' (jerk),
// sampled at dt with u held constant over a period:
//   x_{k+1} = A x_k + B u_k,   p_k = C x_k = c_k - (z_c / g) c''_k           (the model's ZMP)
// Augmented (incremental) system of Kajita 2003, state [e_k; x_k - x_{k-1}], e_k = p_k - p^ref_k:
//   A~ = [1 CA; 0 A],  B~ = [CB; B],  I~ = [1; 0],  F~ = [CA; A],  Q~ = diag(Q_e, 0, 0, 0)
// minimising sum Q_e e_k^2 + R (u_k - u_{k-1})^2. With P the solution of the discrete algebraic
// Riccati equation
//   P = A~' P A~ - A~' P B~ (R + B~' P B~)^-1 B~' P A~ + Q~
// the optimal increment of the input, from the augmented state and the known increments of the
// reference over the horizon (taken constant beyond it), is
//   u_k - u_{k-1} = -G_i e_k - G_x (x_k - x_{k-1}) - sum_{j=1..N} G_p(j) (p^ref_{k+j} - p^ref_{k+j-1})
//   G_i = (R + B~'PB~)^-1 B~'P I~,  G_x = (R + B~'PB~)^-1 B~'P F~,  G_p(1) = -G_i,
//   G_p(j) = (R + B~'PB~)^-1 B~' X_{j-1},  X_1 = -A~c' P I~,  X_j = A~c' X_{j-1},
//   A~c = A~ - B~ (R + B~'PB~)^-1 B~' P A~.
// Summed from rest at the origin, on a reference that never changes and stays at the origin over
// the first horizon, this is Kajita's
//   u_k = -G_i sum_{i<=k} e_i - G_x x_k - sum_{j=1..N} G_p(j) p^ref_{k+j}.
// The incremental form is applied because it stays optimal when the reference changes under way
// (the summed form answers a footprint moved 0.35 s ahead as if it had always been there: a jerk
// step that throws the ZMP tens of centimetres) and it is translation invariant (standing at rest
// anywhere on a reference that stays there is an equilibrium; the truncated summed form is not).
// x and y are independent and share the gains.
#pragma once

#include <Eigen/Core>

namespace legmotion {

/// Settings of the COG pattern generator, which are those of its preview controller.
struct CogSettings {
  double control_period = 0.005;  ///< dt [s]
  double com_height = 0.81;       ///< z_c [m], the constant COG height of the cart-table model
  double gravity = 9.81;          ///< g [m/s^2]
  double preview_horizon = 1.6;   ///< [s]; N = round(preview_horizon / dt) samples
  double weight_zmp = 1.0;        ///< Q_e [1/m^2], weight of the ZMP tracking error
  double weight_input = 1e-6;     ///< R [s^6/m^2], weight of the jerk increment
  /// Throws InvalidArgument naming the field (non-finite, non-positive, horizon under a period).
  void validate() const;
};

/// Gains of the preview controller and the state of both horizontal axes, with the window of
/// ZMP reference samples p^ref_k .. p^ref_{k+N} in a preallocated ring buffer.
class PreviewControl {
 public:
  using Matrix4d = Eigen::Matrix4d;
  using Vector4d = Eigen::Vector4d;
  /// Per-axis state, one column per axis (x, y); rows c, c', c''.
  using AxesState = Eigen::Matrix<double, 3, 2>;

  /// Solves the Riccati equation and computes the gains (throws InvalidArgument on bad settings,
  /// std::runtime_error if the Riccati iteration does not converge).
  explicit PreviewControl(const CogSettings& settings);

  /// Takes the state and the window of `other` (same settings: same gains and window length),
  /// as a shadow of it (the landing look-ahead, landing/landing_lookahead.hpp). Allocation-free.
  void copy_state(const PreviewControl& other);

  /// Puts both axes at rest at `position` and fills the whole window with `reference`.
  void reset(const Eigen::Vector2d& position, const Eigen::Vector2d& reference);

  /// Advances one period with the current window, then shifts the window by one sample,
  /// appending `newest_reference` = p^ref_{k+1+N}. O(N), allocation-free. Samples changed through
  /// set_reference() since the last update are taken as the new plan of the future.
  void update(const Eigen::Vector2d& newest_reference);

  /// Sample j of the window: p^ref_{k+j}, j = 0..N. Writable so that the owner can refresh
  /// the window when the reference changes.
  Eigen::Vector2d reference(int j) const { return window_.col(slot(j)); }
  void set_reference(int j, const Eigen::Vector2d& p) { window_.col(slot(j)) = p; }

  /// Moves the state of both axes by `delta` (rows c, c', c''), keeping the increment
  /// x_k - x_{k-1} of the augmented system: the controller then plans on from the moved state,
  /// its integral of the ZMP error e_k seeing the move (the reference shift of CogGenerator).
  void shift_state(const AxesState& delta) {
    state_ += delta;
    previous_state_ += delta;
  }

  const AxesState& state() const { return state_; }
  /// Model ZMP C x of the current state, per axis.
  Eigen::Vector2d zmp() const { return C_ * state_; }
  /// The jerk applied over the last period, per axis.
  const Eigen::Vector2d& input() const { return input_; }

  const CogSettings& settings() const { return settings_; }
  int preview_length() const { return n_preview_; }

  const Eigen::Matrix3d& A() const { return A_; }
  const Eigen::Vector3d& B() const { return B_; }
  const Eigen::RowVector3d& C() const { return C_; }
  const Matrix4d& augmented_A() const { return At_; }
  const Vector4d& augmented_B() const { return Bt_; }
  const Matrix4d& augmented_Q() const { return Qt_; }
  /// P, the stabilising solution of the discrete algebraic Riccati equation.
  const Matrix4d& riccati_solution() const { return P_; }
  /// The closed loop A~c of the augmented system.
  const Matrix4d& closed_loop() const { return Ac_; }
  double integral_gain() const { return Gi_; }
  const Eigen::RowVector3d& state_gain() const { return Gx_; }
  /// G_p(1..N) (index j-1).
  const Eigen::VectorXd& preview_gains() const { return Gp_; }

 private:
  int slot(int j) const {
    const int s = head_ + j;
    return s > n_preview_ ? s - n_preview_ - 1 : s;
  }

  CogSettings settings_;
  int n_preview_ = 0;
  Eigen::Matrix3d A_;
  Eigen::Vector3d B_;
  Eigen::RowVector3d C_;
  Matrix4d At_, Qt_, P_, Ac_;
  Vector4d Bt_;
  double Gi_ = 0.0;
  Eigen::RowVector3d Gx_;
  Eigen::VectorXd Gp_;

  /// Weights of the window samples: sum_j G_p(j) (p_{k+j} - p_{k+j-1}) = sum_{j=0..N} W(j) p_{k+j}.
  Eigen::VectorXd window_weights_;

  AxesState state_ = AxesState::Zero();
  AxesState previous_state_ = AxesState::Zero();
  Eigen::Vector2d input_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2Xd window_;  ///< N + 1 samples, ring-indexed from head_
  int head_ = 0;
};

}  // namespace legmotion
