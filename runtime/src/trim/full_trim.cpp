#include "hhc/trim/full_trim.hpp"

#include <unsupported/Eigen/NonLinearOptimization>

#include <cmath>
#include <iostream>

#include "hhc/hubloads/hubloads.hpp"

namespace hhc::trim {

namespace {

// One trim evaluation: a converged response of the reduced model and its mean hub loads.
struct Evaluator {
  Evaluator(const response::ModelSource& r, double m, const FullTrimOptions& oo)
      : rotor(r), c(r.rotor_case()), mu(m), o(oo) {}
  const response::ModelSource& rotor;
  const Case& c;
  double mu;
  const FullTrimOptions& o;
  int count = 0;
  double last_theta0 = 1e300;
  response::ModalModel modal;
  response::FourierSeries warm;
  bool have_warm = false;
  bool failed = false;
  std::string failure;

  bool loads(const TrimVariables& x, hubloads::HubLoads& out) {
    ++count;
    if (x.theta0 != last_theta0 || !modal.model) {
      // Section 3.3.3.4 step 2: the coupled modes depend on theta_0.
      modal = rotor.model(x.theta0, o.model, o.elements, o.modes);
      last_theta0 = x.theta0;
    }
    const response::Controls ctl = trimmed_controls(x, mu, c.rotor.blades);
    response::ResponseOptions ro;
    ro.harmonics = o.harmonics;
    ro.tolerance = o.inner_tolerance;
    ro.rtol_min = 1e-12;
    ro.floquet = false;
    const auto r = response::solve_periodic(*modal.model, ctl, ro, modal.labels, have_warm ? &warm : nullptr);
    if (!r.converged) {
      failed = true;
      failure = "inner response did not converge: " + r.failure;
      return false;
    }
    warm = r.y;
    have_warm = true;
    hubloads::HubLoadOptions ho;
    ho.azimuth_points = 16 * c.rotor.blades;
    out = hubloads::compute_hub_loads(c, *modal.model, ctl, r, ho);
    return true;
  }

  // FT1..FT5 scaled by C_W.
  bool residuals(const TrimVariables& x, Eigen::VectorXd& f, hubloads::HubLoads* keep = nullptr) {
    hubloads::HubLoads h;
    if (!loads(x, h)) return false;
    const double CW = c.rotor.weight_coefficient, fA = c.rotor.fuselage_drag_area, hR = c.rotor.fuselage_offset;
    const double ca = std::cos(x.alpha), sa = std::sin(x.alpha);
    f.resize(5);
    f(0) = h.CT + 2 * std::sqrt(mu * mu + x.lambda * x.lambda) * (mu * std::tan(x.alpha) - x.lambda);  // 3.18
    f(1) = h.CM_roll;                                                                                  // 3.19
    f(2) = h.CM_pitch - 0.5 * mu * mu * fA * hR * ca + hR * CW * sa;                                   // 3.20
    f(3) = h.CT * ca + h.CH * sa - CW;                                                                 // 3.21
    f(4) = h.CT * sa - h.CH * ca - 0.5 * mu * mu * fA;                                                 // 3.22
    f /= CW;
    if (keep) *keep = h;
    return f.allFinite();
  }
};

TrimVariables unpack(const Eigen::VectorXd& v) { return {v(0), v(1), v(2), v(3), v(4)}; }

struct PowellFunctor {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  Evaluator* ev;
  std::vector<double>* history;
  int inputs() const { return 5; }
  int values() const { return 5; }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    if (!ev->residuals(unpack(x), f)) return -1;  // a negative return stops the solver
    history->push_back(f.norm());
    if (ev->o.verbose) std::cerr << "  trim evaluation " << ev->count << ": scaled residual " << f.norm() << "\n";
    return 0;
  }
};

// A starting point from momentum and blade-element theory (uniform inflow, rigid blade).
TrimVariables initial_guess(const Case& c, double mu) {
  const double CW = c.rotor.weight_coefficient, sig = c.rotor.solidity, a = c.rotor.lift_curve_slope;
  TrimVariables x;
  x.alpha = std::atan2(0.5 * mu * mu * c.rotor.fuselage_drag_area, CW);
  // lambda = mu tan(alpha) + C_T / (2 sqrt(mu^2 + lambda^2)) by fixed point.
  double lam = std::sqrt(CW / 2);
  for (int i = 0; i < 50; ++i) lam = mu * std::tan(x.alpha) + CW / (2 * std::sqrt(mu * mu + lam * lam));
  x.lambda = lam;
  x.theta0 = (6 * CW / (sig * a) + 1.5 * lam) / (1 + 1.5 * mu * mu);
  x.theta1s = -(8.0 / 3.0 * mu * x.theta0 - 2 * mu * lam) / (1 - 0.5 * mu * mu) * 0.5;
  x.theta1c = 0.0;
  return x;
}

}  // namespace

FullTrimResult full_trim(const response::ModelSource& rotor, double mu, const FullTrimOptions& o,
                         const TrimVariables* start) {
  const Case& c = rotor.rotor_case();
  FullTrimResult res;
  res.mu = mu;
  Evaluator ev(rotor, mu, o);
  const TrimVariables x0 = start ? *start : initial_guess(c, mu);
  Eigen::VectorXd x(5);
  x << x0.lambda, x0.theta0, x0.theta1s, x0.theta1c, x0.alpha;
  PowellFunctor fn{&ev, &res.residual_history};
  Eigen::HybridNonLinearSolver<PowellFunctor> solver(fn);
  solver.parameters.maxfev = o.max_evaluations;
  solver.parameters.xtol = 1e-12;
  solver.parameters.epsfcn = 1e-10;  // forward-difference step ~1e-5 relative (inner norm 1e-9)
  solver.diag.setConstant(5, 1.0);
  solver.useExternalScaling = true;
  solver.solveNumericalDiff(x);
  res.response_evaluations = ev.count;
  res.x = unpack(x);
  Eigen::VectorXd f;
  hubloads::HubLoads h;
  if (ev.failed || !ev.residuals(res.x, f, &h)) {
    res.failure = ev.failure.empty() ? "trim residuals are not finite" : ev.failure;
    return res;
  }
  res.residuals.assign(f.data(), f.data() + f.size());
  res.residual_norm = f.norm();
  res.CT = h.CT, res.CH = h.CH, res.CP = h.CP;
  res.converged = res.residual_norm < o.tolerance;
  if (!res.converged)
    res.failure = "Powell hybrid stopped with scaled residual " + std::to_string(res.residual_norm) + " after " +
                  std::to_string(ev.count) + " response evaluations";
  return res;
}

FullTrimResult hover_trim(const response::ModelSource& rotor, const FullTrimOptions& o) {
  // At mu = 0 the five equations reduce to C_T = C_W with lambda = sqrt(C_T/2) (3.18), zero hub
  // moments and zero in-plane force: the same Powell solve, started from momentum theory.
  return full_trim(rotor, 0.0, o);
}

}  // namespace hhc::trim
