// Relaxed HHC and its convergence prediction. Derivation: docs/hhc.md section 10.
#include "hhc/control/relaxation.hpp"

#include <algorithm>
#include <complex>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hhc::control {

bool valid_relaxation(double alpha) { return std::isfinite(alpha) && alpha > 0.0 && alpha <= 1.0; }

RelaxedController::RelaxedController(std::unique_ptr<Controller> inner, double alpha)
    : inner_(std::move(inner)), alpha_(alpha) {
  if (!inner_) throw std::invalid_argument("RelaxedController: inner controller is null");
  if (!valid_relaxation(alpha_))
    throw std::invalid_argument("RelaxedController: alpha must be finite and in (0, 1]");
}

std::string RelaxedController::name() const { return "relaxed-" + inner_->name(); }

ControlResult RelaxedController::command(const Estimate& estimate, const Eigen::VectorXd& theta,
                                         const Eigen::VectorXd& Z) const {
  ControlResult r = inner_->command(estimate, theta, Z);
  if (alpha_ == 1.0) return r;  // the inner controller exactly (theta + 1 (x - theta) is not x in floating point)
  r.delta_theta = alpha_ * (r.theta - theta);
  r.theta = theta + r.delta_theta;
  return r;
}

double RelaxationPrediction::spectral_radius(double alpha) const {
  double rho = 0.0;
  for (Eigen::Index k = 0; k < eigenvalues.size(); ++k)
    rho = std::max(rho, std::abs(std::complex<double>(1.0, 0.0) - alpha * eigenvalues(k)));
  return rho;
}

RelaxationPrediction predict_relaxation(const Eigen::MatrixXd& A) {
  if (A.rows() != A.cols() || A.size() == 0) throw std::invalid_argument("predict_relaxation: A must be square");
  if (!A.allFinite()) throw std::invalid_argument("predict_relaxation: A must be finite");
  RelaxationPrediction p;
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  p.eigenvalues = es.eigenvalues();
  p.small_alpha_converges = true;
  double amax = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < p.eigenvalues.size(); ++k) {
    const std::complex<double> l = p.eigenvalues(k);
    if (!(l.real() > 0.0)) {
      p.small_alpha_converges = false;
      amax = 0.0;
      break;
    }
    amax = std::min(amax, 2.0 * l.real() / std::norm(l));  // |1 - a l|^2 < 1 <=> a |l|^2 < 2 Re l
  }
  p.alpha_max = amax;
  if (p.alpha_max > 0.0) {
    // rho(alpha) = max_k |1 - alpha lambda_k| is a maximum of convex functions: ternary search on
    // (0, alpha_max) converges to its unique minimum (200 steps shrink the interval by 1e-35).
    double lo = 0.0, hi = p.alpha_max;
    for (int it = 0; it < 200; ++it) {
      const double a = lo + (hi - lo) / 3.0, b = hi - (hi - lo) / 3.0;
      if (p.spectral_radius(a) < p.spectral_radius(b)) hi = b; else lo = a;
    }
    p.alpha_best = 0.5 * (lo + hi);
    p.rho_best = p.spectral_radius(p.alpha_best);
  } else {
    p.alpha_best = 0.0;
    p.rho_best = 1.0;
  }
  return p;
}

Eigen::MatrixXd fixed_gain_iteration_matrix(const Eigen::MatrixXd& T_hat, const Eigen::MatrixXd& T,
                                            const Weights& w) {
  if (T_hat.rows() != T.rows() || T_hat.cols() != T.cols())
    throw std::invalid_argument("fixed_gain_iteration_matrix: T_hat and T must have the same size");
  const FixedGainController fg(T_hat, w);
  // dtheta = -G Z - G_theta theta with Z = Z0 + T theta: theta+ = theta - (G T + G_theta) theta - G Z0.
  // G_theta = A - G T at Z0 = 0 is recovered from one command per unit vector (the controller does
  // not expose it), which keeps this function exactly consistent with FixedGainController.
  const int n = static_cast<int>(T.cols());
  Eigen::MatrixXd A(n, n);
  const Estimate none;
  for (int k = 0; k < n; ++k) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, k);
    const ControlResult r = fg.command(none, e, T * e);
    A.col(k) = -r.delta_theta;
  }
  return A;
}

Eigen::MatrixXd rotate_transfer_inputs(const Eigen::MatrixXd& T, double phi_rad, double gain) {
  if (T.cols() % 2 != 0) throw std::invalid_argument("rotate_transfer_inputs: T needs (sine, cosine) input pairs");
  if (!std::isfinite(phi_rad)) throw std::invalid_argument("rotate_transfer_inputs: phi must be finite");
  if (!(gain > 0.0) || !std::isfinite(gain)) throw std::invalid_argument("rotate_transfer_inputs: gain must be > 0");
  const double c = std::cos(phi_rad), s = std::sin(phi_rad);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(T.cols(), T.cols());
  for (Eigen::Index k = 0; k < T.cols(); k += 2) R.block<2, 2>(k, k) << c, -s, s, c;
  return gain * T * R;
}

}  // namespace hhc::control
