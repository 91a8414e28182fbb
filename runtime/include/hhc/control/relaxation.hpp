#pragma once
// Relaxed HHC (beyond the report: Patt, Liu, Chandrasekar, Bernstein and Friedmann, J. Guidance,
// Control and Dynamics 28(5), 2005). docs/hhc.md section 10.
//
// Any controller's command theta_opt(i) is applied only in part:
//   theta(i+1) = theta(i) + alpha (theta_opt(i) - theta(i)),   0 < alpha <= 1.
// For the deterministic local (fixed-gain) controller with gain K = (T_hat'W T_hat + R)^-1 T_hat'W
// (R = W_theta + W_dtheta; G_theta = (..)^-1 W_theta) on a linear plant Z = Z0 + T theta this is
//   theta(i+1) = (I - alpha A) theta(i) - alpha K Z0,   A = K T + G_theta,
// which converges iff rho(I - alpha A) < 1. With the eigenvalues lambda_k of A that is
//   |1 - alpha lambda_k| < 1 for every k  <=>  Re lambda_k > 0 and alpha < 2 Re lambda_k / |lambda_k|^2,
// so the region in alpha is (0, alpha_max), alpha_max = min_k 2 Re lambda_k / |lambda_k|^2, empty
// when some Re lambda_k <= 0 (the small-alpha condition). One channel with T_hat = g T R(phi)
// (gain ratio g, phase error phi): lambda = e^(+-i phi) / g, alpha_max = 2 g cos(phi).

#include "hhc/control/controller.hpp"

#include <Eigen/Dense>

#include <memory>
#include <string>

namespace hhc::control {

// theta(i+1) = theta(i) + alpha (inner command - theta(i)). Works for every Controller (fixed-gain,
// minimum-variance local/global, LMS inverse, where it multiplies K_cr of 6.84). A command the inner
// controller holds (delta 0) stays held; status and rcond are the inner controller's;
// predicted_cost is the inner controller's value at its own (unrelaxed) command.
class RelaxedController final : public Controller {
 public:
  // alpha in (0, 1] (finite), std::invalid_argument otherwise; inner must not be null.
  RelaxedController(std::unique_ptr<Controller> inner, double alpha);
  ControlResult command(const Estimate& estimate, const Eigen::VectorXd& theta,
                        const Eigen::VectorXd& Z) const override;
  std::string name() const override;
  double alpha() const { return alpha_; }
  const Controller& inner() const { return *inner_; }

 private:
  std::unique_ptr<Controller> inner_;
  double alpha_;
};

// true when alpha is a valid relaxation factor: finite and 0 < alpha <= 1.
bool valid_relaxation(double alpha);

// Prediction for the iteration theta(i+1) = (I - alpha A) theta(i) + const.
struct RelaxationPrediction {
  Eigen::VectorXcd eigenvalues;  // of A
  bool small_alpha_converges = false;  // every Re lambda_k > 0
  double alpha_max = 0.0;        // rho(I - alpha A) < 1 exactly for 0 < alpha < alpha_max (0: never)
  double alpha_best = 0.0;       // minimizer of rho(I - alpha A) over (0, alpha_max) (0: none)
  double rho_best = 1.0;         // rho at alpha_best (>= 1 when the region is empty)
  double spectral_radius(double alpha) const;  // max_k |1 - alpha lambda_k|
  bool converges(double alpha) const { return spectral_radius(alpha) < 1.0; }
};
RelaxationPrediction predict_relaxation(const Eigen::MatrixXd& A);

// A = K T + G_theta of the fixed-gain (deterministic local) controller built on T_hat with weights
// w, applied to a plant with transfer matrix T (m x n both).
Eigen::MatrixXd fixed_gain_iteration_matrix(const Eigen::MatrixXd& T_hat, const Eigen::MatrixXd& T,
                                            const Weights& w);

// T_hat = gain T R(phi) with R(phi) = blockdiag of [[cos phi, -sin phi], [sin phi, cos phi]] on each
// consecutive pair (sine, cosine) of inputs (the columns of 6.92 come in such pairs): every input
// channel's phase is misjudged by phi and its gain by the factor `gain`. Then K T = R(-phi) / gain
// for any full-column-rank T (square or not, W_Z = I, no theta weights): eigenvalues e^(-+i phi)/gain.
// n must be even; std::invalid_argument otherwise or for a non-finite phi / gain <= 0.
Eigen::MatrixXd rotate_transfer_inputs(const Eigen::MatrixXd& T, double phi_rad, double gain = 1.0);

}  // namespace hhc::control
