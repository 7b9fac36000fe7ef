#include "legmotion/cog/preview_control.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "legmotion/common.hpp"
#include "legmotion/input_bounds.hpp"

namespace legmotion {

namespace {
void require_positive(double v, const char* field) {
  if (!std::isfinite(v)) throw InvalidArgument(field, "must be a finite number");
  if (v <= 0.0) throw InvalidArgument(field, "must be positive");
}
}  // namespace

void CogSettings::validate() const {
  require_positive(control_period, "control_period");
  // The generator's bounds (input_bounds.hpp): below 1 ms the Riccati iteration does not
  // converge (the constructor's runtime_error), and the preview window grows without bound.
  if (control_period < bounds::kMinControlPeriod || control_period > bounds::kMaxControlPeriod)
    throw InvalidArgument("control_period", "must be between 0.001 and 0.05 s");
  require_positive(com_height, "com_height");
  require_positive(gravity, "gravity");
  require_positive(preview_horizon, "preview_horizon");
  require_positive(weight_zmp, "weight_zmp");
  require_positive(weight_input, "weight_input");
  if (std::lround(preview_horizon / control_period) < 1)
    throw InvalidArgument("preview_horizon", "must be at least one control_period");
}

PreviewControl::PreviewControl(const CogSettings& settings) : settings_(settings) {
  settings_.validate();
  const double dt = settings_.control_period;
  const double a = settings_.com_height / settings_.gravity;
  n_preview_ = static_cast<int>(std::lround(settings_.preview_horizon / dt));

  A_ << 1.0, dt, dt * dt / 2.0, 0.0, 1.0, dt, 0.0, 0.0, 1.0;
  B_ << dt * dt * dt / 6.0, dt * dt / 2.0, dt;
  C_ << 1.0, 0.0, -a;

  At_.setZero();
  At_(0, 0) = 1.0;
  At_.block<1, 3>(0, 1) = C_ * A_;
  At_.block<3, 3>(1, 1) = A_;
  Bt_(0) = C_ * B_;
  Bt_.tail<3>() = B_;
  Qt_.setZero();
  Qt_(0, 0) = settings_.weight_zmp;
  const double R = settings_.weight_input;
  const Vector4d It = Vector4d::Unit(0);
  Eigen::Matrix<double, 4, 3> Ft;
  Ft.row(0) = C_ * A_;
  Ft.bottomRows<3>() = A_;

  // Riccati recursion from P = Q~: monotone convergence to the stabilising solution
  // (the augmented pair is stabilisable and (Q~^1/2, A~) detectable).
  P_ = Qt_;
  bool converged = false;
  for (int it = 0; it < 1000000; ++it) {
    const Vector4d PB = P_ * Bt_;
    const double s = R + Bt_.dot(PB);
    const Eigen::RowVector4d K = (PB.transpose() * At_) / s;
    Matrix4d next = At_.transpose() * P_ * At_ - At_.transpose() * PB * K + Qt_;
    next = 0.5 * (next + next.transpose());
    const double change = (next - P_).norm();
    P_ = next;
    if (change <= 1e-15 * P_.norm()) {
      converged = true;
      break;
    }
  }
  if (!converged) throw std::runtime_error("PreviewControl: the Riccati iteration did not converge");

  const Vector4d PB = P_ * Bt_;
  const double s = R + Bt_.dot(PB);
  Gi_ = PB.dot(It) / s;
  Gx_ = (PB.transpose() * Ft) / s;
  Ac_ = At_ - Bt_ * ((PB.transpose() * At_) / s);
  Gp_.resize(n_preview_);
  Gp_(0) = -Gi_;
  Vector4d X = -Ac_.transpose() * P_ * It;
  for (int j = 1; j < n_preview_; ++j) {
    Gp_(j) = Bt_.dot(X) / s;
    X = Ac_.transpose() * X;
  }
  window_weights_.resize(n_preview_ + 1);
  for (int j = 0; j <= n_preview_; ++j) {
    const double g_j = j == 0 ? 0.0 : Gp_(j - 1);
    const double g_next = j == n_preview_ ? 0.0 : Gp_(j);
    window_weights_(j) = g_j - g_next;
  }

  window_.setZero(2, n_preview_ + 1);
  reset(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
}

void PreviewControl::copy_state(const PreviewControl& other) {
  state_ = other.state_;
  previous_state_ = other.previous_state_;
  input_ = other.input_;
  window_ = other.window_;  // same size: no allocation
  head_ = other.head_;
}

void PreviewControl::reset(const Eigen::Vector2d& position, const Eigen::Vector2d& reference) {
  state_.setZero();
  state_.row(0) = position.transpose();
  previous_state_ = state_;
  input_.setZero();
  head_ = 0;
  window_.colwise() = reference;
}

void PreviewControl::update(const Eigen::Vector2d& newest_reference) {
  const Eigen::Vector2d e = (C_ * state_).transpose() - window_.col(head_);

  // sum_{j=0..N} W(j) p_{k+j} over the two contiguous parts of the ring.
  const int n = n_preview_;
  const int m = n + 1 - head_;  // samples j = 0..m-1 sit in slots head_ .. n
  Eigen::Vector2d preview = window_.middleCols(head_, m) * window_weights_.head(m);
  if (head_ > 0) preview.noalias() += window_.leftCols(head_) * window_weights_.tail(head_);

  const AxesState increment = state_ - previous_state_;
  input_ += -Gi_ * e - (Gx_ * increment).transpose() - preview;
  previous_state_ = state_;
  state_ = A_ * state_ + B_ * input_.transpose();

  window_.col(head_) = newest_reference;
  head_ = head_ == n ? 0 : head_ + 1;
}

}  // namespace legmotion
