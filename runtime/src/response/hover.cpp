#include "hhc/response/hover.hpp"

#include "hhc/response/augmented.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hhc::response {

namespace {

// Residual and Jacobians at (y, 0, 0) in hover. Unsteady: H = Q/2 exactly (H_f = Q_f = 0 with the
// predictor gain 1/2) for the equilibrium; frozen H = Q_eq/2 for the perturbation system.
void eval_hover(const BladeModel& model, const Controls& c, const Eigen::VectorXd& y, bool steady_h,
                const std::vector<double>& Hfrozen, JacobianMode mode, double fd_step, Evaluation& ev) {
  const int m = model.modes();
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(m);
  const std::size_t ns = model.stations().size();
  std::vector<double> H;
  double kappa = 0.0;
  if (model.options().aero == AeroModel::unsteady) {
    if (steady_h) {
      H.assign(2 * ns, 0.0);
      kappa = 0.5;
    } else {
      H = Hfrozen;
    }
  } else if (model.options().aero == AeroModel::typical_section) {
    throw std::invalid_argument("hover: the typical-section model needs a time history; use --aero quasisteady or unsteady");
  }
  model.evaluate(y, z, z, 0.0, c, H, mode == JacobianMode::analytic, ev, kappa);
  if (mode == JacobianMode::fd) finite_difference_jacobians(model, y, z, z, 0.0, c, H, kappa, fd_step, ev);
}

}  // namespace

HoverResult solve_hover(const BladeModel& model, const Controls& c0, const HoverOptions& opt,
                        const std::vector<std::string>& labels, const std::vector<double>& /*weights: unused*/) {
  if (c0.theta1s != 0.0 || c0.theta1c != 0.0 || c0.hhc.theta_0s != 0.0 || c0.hhc.theta_0c != 0.0 ||
      c0.hhc.theta_cs != 0.0 || c0.hhc.theta_cc != 0.0 || c0.hhc.theta_ss != 0.0 || c0.hhc.theta_sc != 0.0 ||
      std::any_of(c0.ibc.begin(), c0.ibc.end(), [](const control::IbcHarmonic& h) { return h.s != 0.0 || h.c != 0.0; }))
    throw std::invalid_argument("hover: cyclic and HHC pitch must be zero (constant-coefficient problem)");
  Controls c = c0;
  c.mu = 0.0;
  const int m = model.modes();
  HoverResult r;
  r.y0 = Eigen::VectorXd::Zero(m);
  Evaluation ev;
  for (int it = 0; it < opt.max_iterations; ++it) {
    eval_hover(model, c, r.y0, true, {}, opt.jacobian, opt.fd_step, ev);
    const double res = ev.R.norm();
    r.residual_history.push_back(res);
    r.iterations = it;
    if (!std::isfinite(res)) {
      r.failure = "residual is not finite";
      return r;
    }
    if (res < opt.tolerance) {
      r.converged = true;
      break;
    }
    r.y0 -= ev.R_y.fullPivLu().solve(ev.R);  // Newton on Eqn 3.6
  }
  if (!r.converged) {
    r.failure = "Newton did not converge in " + std::to_string(opt.max_iterations) + " iterations";
    return r;
  }
  // Perturbation system (3.7) with H frozen at its equilibrium value Q/2 (unsteady model).
  std::vector<double> Hf;
  if (model.options().aero == AeroModel::unsteady) {
    Hf.resize(model.stations().size());
    for (std::size_t s = 0; s < Hf.size(); ++s) Hf[s] = 0.5 * ev.stations[s].Q;
  }
  eval_hover(model, c, r.y0, false, Hf, opt.jacobian, opt.fd_step, ev);
  Eigen::PartialPivLU<Eigen::MatrixXd> A(ev.R_ydd);
  r.S = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  r.S.topRightCorner(m, m).setIdentity();
  r.S.bottomLeftCorner(m, m) = -A.solve(ev.R_y);
  r.S.bottomRightCorner(m, m) = -A.solve(ev.R_yd);
  Eigen::EigenSolver<Eigen::MatrixXd> es(r.S);
  // Identification by participation, one conjugate pair per vacuum mode (label_exponents,
  // docs/stability.md section 5).
  std::vector<AugmentedExponent> id;
  label_exponents(es.eigenvectors(), m, 0, labels, {}, id);
  for (int j = 0; j < 2 * m; ++j) {
    FloquetExponent e = id[static_cast<std::size_t>(j)];
    e.real = es.eigenvalues()(j).real();
    e.imag = es.eigenvalues()(j).imag();
    r.eigenvalues.push_back(e);
  }
  std::stable_sort(r.eigenvalues.begin(), r.eigenvalues.end(), [](const FloquetExponent& a, const FloquetExponent& b) {
    if (a.mode != b.mode) return a.mode < b.mode;
    return a.imag > b.imag;
  });
  return r;
}

}  // namespace hhc::response
