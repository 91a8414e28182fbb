#include "hhc/trim/full_trim.hpp"

#include "hhc/response/harmonic_balance.hpp"

#include <unsupported/Eigen/NonLinearOptimization>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>

namespace hhc::trim {

const char* to_string(TrimModel m) { return m == TrimModel::reported ? "reported" : "reduced"; }
const char* to_string(TrimAlgorithm a) {
  return a == TrimAlgorithm::newton_hb ? "newton-hb" : a == TrimAlgorithm::quasi_newton ? "quasi-newton" : "automatic";
}

std::vector<double> trim_residuals(const Case& c, double mu, const TrimVariables& x, const hubloads::HubLoads& h) {
  const double CW = c.rotor.weight_coefficient, fA = c.rotor.fuselage_drag_area, hR = c.rotor.fuselage_offset;
  const double ca = std::cos(x.alpha), sa = std::sin(x.alpha);
  std::vector<double> f(5);
  f[0] = h.CT + 2 * std::sqrt(mu * mu + x.lambda * x.lambda) * (mu * std::tan(x.alpha) - x.lambda);  // 3.18
  f[1] = h.CM_roll;                                                                                  // 3.19
  f[2] = h.CM_pitch - 0.5 * mu * mu * fA * hR * ca + hR * CW * sa;                                   // 3.20
  f[3] = h.CT * ca + h.CH * sa - CW;                                                                 // 3.21
  f[4] = h.CT * sa - h.CH * ca - 0.5 * mu * mu * fA;                                                 // 3.22
  for (auto& v : f) v /= CW;
  return f;
}

hubloads::HubLoads hover_hub_loads(const Case& c, const response::BladeModel& model, const response::Controls& ctl,
                                   const Eigen::VectorXd& y0) {
  response::ResponseResult r;
  r.converged = true;
  r.y = response::FourierSeries::zero(static_cast<int>(y0.size()), 0);
  r.y.c.col(0) = y0;
  return hubloads::compute_hub_loads(c, model, ctl, r);
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct ModelSpec {
  int elements = 0, modes = 0, harmonics = 0;
  int hub_azimuth_points = 0;  // 0: compute_hub_loads' default
  int hub_span_gauss_points = 0;
};

// One trim evaluation on one model: a converged response and its mean hub loads. The model is
// asked of the rotor (RotorAnalysis: its cached modes at theta_0), never assembled here.
struct Evaluator {
  Evaluator(const response::ModelSource& r, double m, const FullTrimOptions& oo, ModelSpec s)
      : rotor(r), c(r.rotor_case()), mu(m), o(oo), spec(s) {}
  const response::ModelSource& rotor;
  const Case& c;
  double mu;
  const FullTrimOptions& o;
  ModelSpec spec;
  int count = 0;
  double last_theta0 = 1e300;
  response::ModalModel modal, hub_modal;
  response::FourierSeries warm;
  bool have_warm = false;
  std::string failure;
  response::ResponseResult last;  // of the last successful evaluation
  hubloads::HubLoads last_loads;

  bool loads(const TrimVariables& x, hubloads::HubLoads& out) {
    ++count;
    if (x.theta0 != last_theta0 || !modal.model) {
      // Section 3.3.3.4 step 2: the coupled modes depend on theta_0.
      modal = rotor.model(x.theta0, o.model, spec.elements, spec.modes);
      if (spec.hub_span_gauss_points > 0) {
        response::ModelOptions mh = o.model;
        mh.span_gauss_points = spec.hub_span_gauss_points;
        hub_modal = rotor.model(x.theta0, mh, spec.elements, spec.modes);
      } else {
        hub_modal = {};
      }
      last_theta0 = x.theta0;
    }
    response::Controls ctl = trimmed_controls(x, mu, c.rotor.blades);
    ctl.hhc = o.hhc;  // re-trim with pitch inputs held fixed (beyond the report; zero by default)
    ctl.ibc = o.ibc;
    response::ResponseOptions ro = o.response;
    ro.harmonics = spec.harmonics;
    ro.tolerance = o.inner_tolerance;
    ro.convergence = response::Convergence::norm;
    ro.rtol_min = std::min(ro.rtol_min, 1e-12);
    ro.floquet = false;
    ro.verbose = false;
    auto r = response::solve_periodic(*modal.model, ctl, ro, modal.labels, have_warm ? &warm : nullptr);
    if (!r.converged) {
      failure = "inner response did not converge: " + r.failure;
      return false;
    }
    warm = r.y;
    have_warm = true;
    hubloads::HubLoadOptions ho;
    ho.azimuth_points = spec.hub_azimuth_points;
    ho.threads = ro.threads;
    out = hubloads::compute_hub_loads(c, hub_modal.model ? *hub_modal.model : *modal.model, ctl, r, ho);
    last = std::move(r);
    last_loads = out;
    return true;
  }

  // FT1..FT5 scaled by C_W.
  bool residuals(const TrimVariables& x, Eigen::VectorXd& f) {
    hubloads::HubLoads h;
    if (!loads(x, h)) return false;
    const auto v = trim_residuals(c, mu, x, h);
    f = Eigen::Map<const Eigen::VectorXd>(v.data(), 5);
    if (!f.allFinite()) {
      failure = "trim residuals are not finite";
      return false;
    }
    return true;
  }
};

TrimVariables unpack(const Eigen::VectorXd& v) { return {v(0), v(1), v(2), v(3), v(4)}; }
Eigen::VectorXd pack(const TrimVariables& t) {
  Eigen::VectorXd x(5);
  x << t.lambda, t.theta0, t.theta1s, t.theta1c, t.alpha;
  return x;
}

struct PowellFunctor {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  Evaluator* ev;
  std::vector<double>* history;
  const char* what;
  double stop_below = 0.0;       // > 0: stop the solver at the first point below this residual norm
  Eigen::VectorXd* best_x = nullptr;  // that point (with stop_below)
  int inputs() const { return 5; }
  int values() const { return 5; }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    if (!ev->residuals(unpack(x), f)) return -1;  // a negative return stops the solver
    if (history) history->push_back(f.norm());
    if (ev->o.verbose) std::cerr << "  " << what << " trim evaluation " << ev->count << ": scaled residual " << f.norm() << "\n";
    if (stop_below > 0.0 && f.norm() < stop_below) {
      *best_x = x;
      return -1;
    }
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

// Powell's hybrid method with forward differences on one evaluator; returns the final x. With
// stop_below > 0 it stops as soon as the residual norm is below it (the accelerator: its solution is
// only a starting point, ~1e-3 from the reported model's).
Eigen::VectorXd powell(Evaluator& ev, Eigen::VectorXd x, int max_evaluations, std::vector<double>* history,
                       const char* what, double stop_below = 0.0) {
  Eigen::VectorXd best;
  PowellFunctor fn{&ev, history, what, stop_below, &best};
  Eigen::HybridNonLinearSolver<PowellFunctor> solver(fn);
  solver.parameters.maxfev = max_evaluations;
  solver.parameters.xtol = 1e-12;
  solver.parameters.epsfcn = 1e-10;  // forward-difference step ~1e-5 relative (inner norm 1e-9)
  solver.diag.setConstant(5, 1.0);
  solver.useExternalScaling = true;
  solver.solveNumericalDiff(x);
  return best.size() == 5 ? best : x;
}

// Forward-difference Jacobian of the scaled residuals at x (f0 = residuals at x). Step 1e-5 in
// every variable (radians, inflow ratio): 1e4 times the inner tolerance, small against the
// curvature (trim variables of order 0.01-0.2).
bool fd_jacobian(Evaluator& ev, const Eigen::VectorXd& x, const Eigen::VectorXd& f0, Eigen::MatrixXd& J) {
  constexpr double h = 1e-5;
  J.resize(5, 5);
  Eigen::VectorXd f;
  for (int k = 0; k < 5; ++k) {
    Eigen::VectorXd xp = x;
    xp(k) += h;
    if (!ev.residuals(unpack(xp), f)) return false;
    J.col(k) = (f - f0) / h;
  }
  return true;
}

std::string spec_label(const char* what, const ModelSpec& s) {
  return fmt::format("{}: {} elements, {} modes, {} harmonics", what, s.elements, s.modes, s.harmonics);
}

// The smallest mode count >= at_least whose modes (at collective theta0, `elements` elements)
// contain a lag-, a flap- and a torsion-dominated mode (capped at 3 modes per element and motion).
int modes_with_all_motions(const response::ModelSource& rotor, int elements, int at_least, double theta0) {
  const int cap = 3 * (elements + 1) + 3;
  for (int n = at_least; n <= cap; ++n) {
    try {
      const auto ms = rotor.modes(theta0, elements, n);
      bool lag = false, flap = false, tor = false;
      for (const auto& m : ms->modes()) {
        lag |= m.dominant == structure::Motion::lag;
        flap |= m.dominant == structure::Motion::flap;
        tor |= m.dominant == structure::Motion::torsion;
      }
      if (lag && flap && tor) return n;
    } catch (const std::exception&) {
      break;  // fewer modes than requested in this discretization
    }
  }
  return -1;
}

void finish(FullTrimResult& res, const Evaluator& ev, const Eigen::VectorXd& x, const Eigen::VectorXd& f,
            double tolerance) {
  res.x = unpack(x);
  res.residuals.assign(f.data(), f.data() + f.size());
  res.residual_norm = f.norm();
  res.CT = ev.last_loads.CT, res.CH = ev.last_loads.CH, res.CP = ev.last_loads.CP;
  res.y = ev.last.y;
  res.converged = f.allFinite() && res.residual_norm < tolerance;
}

// ---- Newton with the exact sensitivity of the harmonic-balance solution (TrimAlgorithm::newton_hb) ----

// Coordinates of the modal basis `from` in the basis `to` (same elements): the least-squares map
// T (m x m) of the finite-element vectors, phi_from ~ phi_to T, so that y_to = T y_from describes the
// same displacement. For nearby collectives T = I + O(d theta_0) (the modes are continuous), and a
// reordering or a change of sign or normalization of a mode between the two sets is a signed
// permutation or a scaling in T: the sensitivity and the warm start never see a jump of the basis.
Eigen::MatrixXd basis_map(const structure::ModeSet& from, const structure::ModeSet& to) {
  const int m = from.size(), n = static_cast<int>(from.mode(0).dofs.size());
  Eigen::MatrixXd A(n, m), B(n, m);
  for (int k = 0; k < m; ++k) A.col(k) = from.mode(k).dofs, B.col(k) = to.mode(k).dofs;
  return B.colPivHouseholderQr().solve(A);
}

struct HbPoint {
  Eigen::VectorXd u;                 // lambda, theta0, theta1s, theta1c, alpha
  response::ModalModel modal, hub_modal;
  response::ResponseResult r;        // converged harmonic-balance response
  hubloads::HubLoads loads;
  Eigen::VectorXd f;                 // FT1..FT5 / C_W
};

// The reported model with harmonic-balance responses: converged responses and their trim
// residuals, and the trim Jacobian by the sensitivity of the harmonic-balance solution.
struct HbTrim {
  HbTrim(const response::ModelSource& r, double m, const FullTrimOptions& oo, const ModelSpec& s, FullTrimResult& rs)
      : rotor(r), c(r.rotor_case()), mu(m), o(oo), rep(s), res(rs) {
    ro = o.response;
    ro.solver = response::PeriodicSolver::harmonic_balance;
    ro.harmonics = rep.harmonics;
    ro.tolerance = o.inner_tolerance;
    ro.convergence = response::Convergence::norm;
    ro.floquet = false;
    ro.verbose = false;
  }
  const response::ModelSource& rotor;
  const Case& c;
  double mu;
  const FullTrimOptions& o;
  ModelSpec rep;
  FullTrimResult& res;  // counters and times
  response::ResponseOptions ro;
  std::string failure;
  // Step of the differences of the collocation residual and of the hub loads at fixed Y (radians,
  // inflow ratio). No inner solve is differenced, so only round-off bounds it from below (about
  // 1e-16 / 1e-6 relative error of the derivatives) against a truncation error ~1e-6 relative.
  static constexpr double h = 1e-6;

  response::Controls controls(const Eigen::VectorXd& u) const {
    response::Controls ctl = trimmed_controls(unpack(u), mu, c.rotor.blades);
    ctl.hhc = o.hhc;
    ctl.ibc = o.ibc;
    return ctl;
  }
  void models(HbPoint& p) const {
    p.modal = rotor.model(p.u(1), o.model, rep.elements, rep.modes);  // modes at theta_0 (3.3.3.4 step 2)
    if (rep.hub_span_gauss_points > 0) {
      response::ModelOptions mh = o.model;
      mh.span_gauss_points = rep.hub_span_gauss_points;
      p.hub_modal = rotor.model(p.u(1), mh, rep.elements, rep.modes);
    }
  }
  // The trim residuals of the hub loads of harmonics Y at controls u on p's model; azimuths < 0:
  // the reported quadrature.
  Eigen::VectorXd residuals_at(const HbPoint& p, const Eigen::MatrixXd& Y, const Eigen::VectorXd& u,
                               hubloads::HubLoads* out, int azimuths = -1) {
    ++res.hub_load_evaluations;
    const auto t = Clock::now();
    response::ResponseResult r;
    r.converged = true;
    r.y = response::FourierSeries{Y};
    hubloads::HubLoadOptions ho;
    ho.azimuth_points = azimuths >= 0 ? azimuths : rep.hub_azimuth_points;
    ho.threads = ro.threads;
    const auto hl = hubloads::compute_hub_loads(c, p.hub_modal.model ? *p.hub_modal.model : *p.modal.model, controls(u), r, ho);
    if (out) *out = hl;
    const auto v = trim_residuals(c, mu, unpack(u), hl);
    res.time_hub_loads_s += seconds_since(t);
    return Eigen::Map<const Eigen::VectorXd>(v.data(), 5);
  }
  // A converged response at p.u from the warm start Y0 (coordinates in p's modal basis), its loads
  // and residuals.
  bool solve(HbPoint& p, const Eigen::MatrixXd* Y0) {
    const auto t = Clock::now();
    models(p);
    ++res.response_evaluations;
    const response::FourierSeries warm{Y0 ? *Y0 : Eigen::MatrixXd()};
    p.r = response::solve_periodic(*p.modal.model, controls(p.u), ro, p.modal.labels, Y0 ? &warm : nullptr);
    res.time_solves_s += seconds_since(t);
    if (!p.r.converged) {
      failure = "inner harmonic-balance response did not converge: " + p.r.failure;
      return false;
    }
    p.f = residuals_at(p, p.r.y.c, p.u, &p.loads);
    if (!p.f.allFinite()) {
      failure = "trim residuals are not finite";
      return false;
    }
    return true;
  }
  // At the converged point p: the sensitivity dY/du = -R_Y^-1 R_u (nx x 5, Y vectorized
  // column-major) and the trim Jacobian J = dF/du along (dY/du_j, e_j).
  bool jacobian(const HbPoint& p, Eigen::MatrixXd& J, Eigen::MatrixXd& dYdu) {
    const auto t = Clock::now();
    const double hub_before = res.time_hub_loads_s;
    const int m = rep.modes, nc = 2 * rep.harmonics + 1, nx = m * nc;
    const Eigen::MatrixXd& Y = p.r.y.c;
    response::HarmonicBalanceEquations eq(*p.modal.model, rep.harmonics, ro.collocation, ro.threads);
    Eigen::MatrixXd RY;
    const Eigen::MatrixXd R0 = eq.residual(Y, controls(p.u), &RY);
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(RY);
    J.resize(5, 5);
    dYdu.resize(nx, 5);
    // The loads of the differences with o.jacobian_hub_azimuths azimuths (the base point too, so
    // that both sides of each difference use the same quadrature).
    const int az = o.jacobian_hub_azimuths;
    const Eigen::VectorXd f0 = az > 0 ? residuals_at(p, Y, p.u, nullptr, az) : p.f;
    for (int j = 0; j < 5; ++j) {
      HbPoint q;
      q.u = p.u;
      q.u(j) += h;
      Eigen::MatrixXd Ru, T = Eigen::MatrixXd::Identity(m, m);
      if (j == 1) {
        // theta_0: the modes at theta_0 + h; T maps p's coordinates to theirs (the same
        // displacement), T^T the virtual work back to p's coordinates.
        models(q);
        T = basis_map(*p.modal.modes, *q.modal.modes);
        response::HarmonicBalanceEquations eqh(*q.modal.model, rep.harmonics, ro.collocation, ro.threads);
        Ru = (T.transpose() * eqh.residual(T * Y, controls(q.u)) - R0) / h;
      } else {
        q.modal = p.modal, q.hub_modal = p.hub_modal;
        Ru = (eq.residual(Y, controls(q.u)) - R0) / h;
      }
      const Eigen::VectorXd dy = -lu.solve(Eigen::Map<const Eigen::VectorXd>(Ru.data(), nx));
      dYdu.col(j) = dy;
      // dF/du_j: the loads at (T (Y + h dY/du_j), u + h e_j).
      const Eigen::MatrixXd Yj = T * (Y + h * Eigen::Map<const Eigen::MatrixXd>(dy.data(), m, nc));
      J.col(j) = (residuals_at(q, Yj, q.u, nullptr, az > 0 ? az : -1) - f0) / h;
    }
    res.time_sensitivity_s += seconds_since(t) - (res.time_hub_loads_s - hub_before);
    if (!J.allFinite() || !dYdu.allFinite()) {
      failure = "newton-hb trim: the trim Jacobian is not finite";
      return false;
    }
    return true;
  }
};

FullTrimResult newton_hb_trim(const response::ModelSource& rotor, double mu, const FullTrimOptions& o,
                              const TrimVariables& x0, const ModelSpec& rep, FullTrimResult res) {
  const auto t0 = Clock::now();
  res.algorithm = TrimAlgorithm::newton_hb;
  HbTrim hb(rotor, mu, o, rep, res);
  auto log = [&](const std::string& what) {
    if (o.verbose) std::cerr << "  newton-hb trim " << what << "\n";
  };
  auto finish_at = [&](const HbPoint& p, bool ok) {
    res.x = unpack(p.u);
    if (p.f.size() == 5) {
      res.residuals.assign(p.f.data(), p.f.data() + 5);
      res.residual_norm = p.f.norm();
      res.CT = p.loads.CT, res.CH = p.loads.CH, res.CP = p.loads.CP;
      res.y = p.r.y;
    }
    res.converged = ok && p.f.size() == 5 && p.f.allFinite() && res.residual_norm < o.tolerance;
    if (!res.converged && res.failure.empty())
      res.failure = hb.failure.empty() ? fmt::format("newton-hb trim: scaled residual {:.3e}", res.residual_norm) : hb.failure;
    res.time_reported_s = seconds_since(t0);
    return res;
  };

  HbPoint p;
  p.u = pack(x0);
  if (!hb.solve(p, nullptr)) return finish_at(p, false);
  res.residual_history.push_back(p.f.norm());
  log(fmt::format("start: scaled residual {:.3e}", p.f.norm()));
  const double aim = 0.1 * o.tolerance;  // as the quasi-Newton trim: a margin of 10 for the reported response
  const int m = rep.modes, nc = 2 * rep.harmonics + 1;
  while (p.f.norm() >= aim) {
    if (res.response_evaluations >= o.max_evaluations) {
      hb.failure = fmt::format("newton-hb trim stopped with scaled residual {:.3e} after {} responses", p.f.norm(),
                               res.response_evaluations);
      return finish_at(p, false);
    }
    Eigen::MatrixXd J, dYdu;
    if (!hb.jacobian(p, J, dYdu)) return finish_at(p, false);
    ++res.newton_iterations;
    res.jacobian = J;
    Eigen::FullPivLU<Eigen::MatrixXd> jlu(J);
    if (!jlu.isInvertible()) {
      hb.failure = fmt::format("newton-hb trim: trim Jacobian singular (rank {} of 5)", jlu.rank());
      return finish_at(p, false);
    }
    const Eigen::VectorXd du = jlu.solve(-p.f);
    // Backtracking: the step halved up to 3 times until the residual norm decreases; each trial
    // warm-started from the first-order prediction Y + dY/du t du, in the trial's modal basis.
    bool accepted = false;
    double t = 1.0;
    HbPoint trial;
    for (int ls = 0; ls < 4 && !accepted; ++ls, t *= 0.5) {
      trial = HbPoint{};
      trial.u = p.u + t * du;
      hb.models(trial);
      const Eigen::VectorXd dYv = dYdu * (t * du);
      const Eigen::MatrixXd Ypred = basis_map(*p.modal.modes, *trial.modal.modes) *
                                    (p.r.y.c + Eigen::Map<const Eigen::MatrixXd>(dYv.data(), m, nc));
      if (!hb.solve(trial, &Ypred)) {
        hb.failure.clear();  // an unconvergeable trial point: shorten the step
        continue;
      }
      accepted = trial.f.norm() < p.f.norm();
      log(fmt::format("iteration {} step {}: scaled residual {:.3e} ({} harmonic-balance iterations)",
                      res.newton_iterations, t, trial.f.norm(), trial.r.iterations));
    }
    if (!accepted) {
      hb.failure = fmt::format("newton-hb trim: no descent along the Newton step (scaled residual {:.3e})", p.f.norm());
      return finish_at(p, false);
    }
    p = std::move(trial);
    res.residual_history.push_back(p.f.norm());
  }
  return finish_at(p, true);
}

ModelSpec reported_spec(const Case& c, const FullTrimOptions& o) {
  return {o.elements > 0 ? o.elements : c.discretization.elements, o.modes > 0 ? o.modes : c.discretization.modes,
          o.harmonics > 0 ? o.harmonics : c.discretization.harmonics, 0, o.hub_span_gauss_points};
}

}  // namespace

namespace {

constexpr double kContinuationStep = 0.05;  // in mu (docs/trim.md, "Continuation in mu")

FullTrimResult full_trim_from(const response::ModelSource& rotor, double mu, const FullTrimOptions& o,
                              const TrimVariables* start) {
  const Case& c = rotor.rotor_case();
  FullTrimResult res;
  res.mu = mu;
  res.trim_model = o.trim_model;
  const TrimVariables x0 = start ? *start : initial_guess(c, mu);
  ModelSpec reduced{o.reduced_elements, o.reduced_modes, o.reduced_harmonics, 16 * c.rotor.blades, 0};
  const auto t0 = Clock::now();

  if (o.trim_model == TrimModel::reduced) {
    // The report's trim model (section 3.3.3.3), converged on its own residuals.
    res.model_label = spec_label("reduced model of section 3.3.3.3 (does not trim the reported model)", reduced);
    Evaluator ev(rotor, mu, o, reduced);
    Eigen::VectorXd x = powell(ev, pack(x0), o.max_evaluations, &res.residual_history, "reduced");
    res.response_evaluations = ev.count;
    Eigen::VectorXd f;
    if (!ev.failure.empty() || !ev.residuals(unpack(x), f)) {
      res.x = unpack(x);
      res.failure = ev.failure.empty() ? "trim residuals are not finite" : ev.failure;
      return res;
    }
    finish(res, ev, x, f, o.tolerance);
    res.time_reported_s = seconds_since(t0);
    if (!res.converged)
      res.failure = fmt::format("Powell hybrid stopped with scaled residual {:.3e} after {} response evaluations",
                                res.residual_norm, ev.count);
    return res;
  }

  // The reported model.
  const ModelSpec rep = reported_spec(c, o);
  res.model_label = spec_label("reported model", rep);
  const bool hb = o.response.solver == response::PeriodicSolver::harmonic_balance;
  const TrimAlgorithm algorithm =
      o.algorithm == TrimAlgorithm::automatic ? (hb ? TrimAlgorithm::newton_hb : TrimAlgorithm::quasi_newton) : o.algorithm;
  if (algorithm == TrimAlgorithm::newton_hb) {
    if (o.model.aero == response::AeroModel::typical_section) {
      res.failure = "newton-hb trim: the typical-section model is not supported (quasisteady and unsteady only)";
      return res;
    }
    return newton_hb_trim(rotor, mu, o, x0, rep, res);
  }
  Evaluator ev(rotor, mu, o, rep);

  // 1. Accelerator. Its solution starts the iteration and its trim Jacobian there is the first
  //    Broyden matrix. (a) By default the Newton trim with the harmonic-balance sensitivity on the
  //    same reported model (harmonic-balance responses): the two periodic solvers' trims differ by
  //    their truncation only (~1e-5 deg), so the Broyden iteration on the quasilinearization's
  //    residuals starts next to its solution with a near-exact Jacobian. (b) Otherwise, or when (a)
  //    fails: the reduced model with the lowest lag, flap and torsion modes, by Powell; skipped when
  //    it would not be smaller than the reported model.
  Eigen::VectorXd x = pack(x0);
  Eigen::MatrixXd J;
  bool have_J = false, J_fresh = false;
  res.accelerator = "none";
  if (o.accelerator == TrimAccelerator::harmonic_balance && o.model.aero != response::AeroModel::typical_section &&
      !hb) {
    FullTrimOptions oh = o;
    oh.response.solver = response::PeriodicSolver::harmonic_balance;
    oh.algorithm = TrimAlgorithm::newton_hb;
    FullTrimResult rh;
    rh.mu = mu;
    rh.trim_model = o.trim_model;
    rh = newton_hb_trim(rotor, mu, oh, x0, rep, rh);
    res.accelerator_evaluations = rh.response_evaluations;
    if (rh.converged) {
      x = pack(rh.x);
      res.accelerator = "newton-hb";
      if (rh.jacobian.rows() == 5 && rh.jacobian.cols() == 5 && rh.jacobian.allFinite()) J = rh.jacobian, have_J = true;
    }
    if (o.verbose)
      std::cerr << fmt::format("  accelerator (newton-hb, {}): {} responses, {}\n", spec_label("reported", rep),
                               rh.response_evaluations, rh.converged ? "converged" : "failed: " + rh.failure);
  }
  reduced.modes = modes_with_all_motions(rotor, reduced.elements, o.reduced_modes, x0.theta0);
  const bool accelerate = res.accelerator == "none" && reduced.modes > 0 && reduced.elements <= rep.elements &&
                          reduced.modes <= rep.modes && reduced.harmonics <= rep.harmonics &&
                          (reduced.elements < rep.elements || reduced.modes < rep.modes || reduced.harmonics < rep.harmonics);
  if (accelerate) {
    Evaluator acc(rotor, mu, o, reduced);
    const Eigen::VectorXd xa = powell(acc, x, o.max_evaluations, nullptr, "accelerator", 1e-6);
    Eigen::VectorXd fa;
    if (acc.failure.empty() && acc.residuals(unpack(xa), fa) && fd_jacobian(acc, xa, fa, J) && J.allFinite()) {
      x = xa;
      have_J = true;
      res.accelerator = "reduced";
    }
    // A failed accelerator only costs time: the reported trim starts from the estimate instead.
    res.accelerator_evaluations += acc.count;
    if (o.verbose)
      std::cerr << fmt::format("  accelerator ({}): {} responses, scaled residual {:.3e}\n",
                               spec_label("reduced", reduced), acc.count, fa.size() == 5 ? fa.norm() : -1.0);
  }
  res.time_accelerator_s = seconds_since(t0);
  const auto t1 = Clock::now();

  // 2. Quasi-Newton (Broyden) on the reported model's residuals, with backtracking; a
  //    finite-difference Jacobian of the reported model when the Broyden matrix gives no descent.
  Eigen::VectorXd f;
  auto fail = [&](const std::string& why) {
    res.x = unpack(x);
    res.failure = why;
    res.response_evaluations = ev.count;
    res.time_reported_s = seconds_since(t1);
    return res;
  };
  if (!ev.residuals(unpack(x), f)) return fail(ev.failure);
  res.residual_history.push_back(f.norm());
  response::ResponseResult best_r = ev.last;
  hubloads::HubLoads best_h = ev.last_loads;
  auto log = [&](const char* what) {
    if (o.verbose) std::cerr << fmt::format("  reported trim {} {}: scaled residual {:.3e}\n", what, ev.count, f.norm());
  };
  log("evaluation");
  // Iterated to 0.1 of the tolerance: a margin of 10 for the reported response, re-solved from this
  // trim's last response at the same inner tolerance (its residuals differ by ~1e-9).
  const double aim = 0.1 * o.tolerance;
  while (f.norm() >= aim) {
    if (ev.count >= o.max_evaluations && f.norm() < o.tolerance) break;
    if (ev.count >= o.max_evaluations)
      return fail(fmt::format("reported-model trim stopped with scaled residual {:.3e} after {} response evaluations",
                              f.norm(), ev.count));
    if (!have_J) {
      if (!fd_jacobian(ev, x, f, J)) return fail(ev.failure);
      have_J = J_fresh = true;
      ++res.jacobian_refreshes;
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(J);
    if (!lu.isInvertible()) {
      if (J_fresh) return fail(fmt::format("trim Jacobian singular (rank {} of 5)", lu.rank()));
      have_J = false;
      continue;
    }
    const Eigen::VectorXd dx = lu.solve(-f);
    bool accepted = false;
    double t = 1.0;
    Eigen::VectorXd xt, ft;
    for (int ls = 0; ls < 4 && !accepted; ++ls, t *= 0.5) {
      xt = x + t * dx;
      if (!ev.residuals(unpack(xt), ft)) {
        ev.failure.clear();  // an unconvergeable trial point: shorten the step
        continue;
      }
      accepted = ft.norm() < f.norm();
    }
    if (!accepted) {
      if (J_fresh) return fail(fmt::format("no descent along the quasi-Newton step (scaled residual {:.3e})", f.norm()));
      have_J = false;  // refresh the Jacobian from the reported model and retry
      continue;
    }
    const Eigen::VectorXd s = xt - x, df = ft - f;
    J += (df - J * s) * s.transpose() / s.squaredNorm();  // Broyden's (good) update
    J_fresh = false;
    x = xt, f = ft;
    best_r = ev.last, best_h = ev.last_loads;
    res.residual_history.push_back(f.norm());
    log("evaluation");
  }
  ev.last = std::move(best_r), ev.last_loads = best_h;
  res.response_evaluations = ev.count;
  finish(res, ev, x, f, o.tolerance);
  res.time_reported_s = seconds_since(t1);
  return res;
}

}  // namespace

FullTrimResult full_trim(const response::ModelSource& rotor, double mu, const FullTrimOptions& o,
                         const TrimVariables* start) {
  FullTrimResult res = full_trim_from(rotor, mu, o, start);
  if (res.converged || start || mu <= kContinuationStep) return res;
  // Continuation in mu (docs/trim.md): from momentum theory the iteration can step into controls
  // where the response does not converge (the report's ordered aerodynamic loads at mu 0.4, whose
  // trim lies far from the momentum-theory estimate: docs/ordering.md 6.4). Trim at mu - 3 step,
  // ..., mu, the first from momentum theory, each next one from the previous trim.
  std::vector<double> path;
  for (double m = mu - 3 * kContinuationStep; m < mu - 1e-9; m += kContinuationStep)
    if (m > 0.0) path.push_back(m);
  path.push_back(mu);
  FullTrimResult r;
  int evaluations = res.response_evaluations, accelerator = res.accelerator_evaluations;
  TrimVariables x;
  const TrimVariables* from = nullptr;
  for (double m : path) {
    r = full_trim_from(rotor, m, o, from);
    evaluations += r.response_evaluations, accelerator += r.accelerator_evaluations;
    if (!r.converged) {
      res.failure += fmt::format("; continuation in mu failed at mu {:g}: {}", m, r.failure);
      res.response_evaluations = evaluations, res.accelerator_evaluations = accelerator;
      return res;
    }
    x = r.x;
    from = &x;
  }
  r.response_evaluations = evaluations, r.accelerator_evaluations = accelerator;
  r.continuation = path;
  return r;
}

bool trim_jacobian_hb(const response::ModelSource& rotor, double mu, const FullTrimOptions& o, const TrimVariables& x,
                      Eigen::MatrixXd& J, Eigen::VectorXd* f, std::string* failure) {
  FullTrimResult counters;
  HbTrim hb(rotor, mu, o, reported_spec(rotor.rotor_case(), o), counters);
  HbPoint p;
  p.u = pack(x);
  Eigen::MatrixXd dYdu;
  const bool ok = hb.solve(p, nullptr) && hb.jacobian(p, J, dYdu);
  if (f && p.f.size() == 5) *f = p.f;
  if (failure) *failure = hb.failure;
  return ok;
}

FullTrimResult hover_trim(const response::ModelSource& rotor, const FullTrimOptions& o) {
  const Case& c = rotor.rotor_case();
  FullTrimResult res;
  res.mu = 0.0;
  res.trim_model = TrimModel::reported;
  const int E = o.elements > 0 ? o.elements : c.discretization.elements;
  const int M = o.modes > 0 ? o.modes : c.discretization.modes;
  res.model_label = fmt::format("reported hover model: {} elements, {} modes, constant-coefficient equilibrium", E, M);
  const double CW = c.rotor.weight_coefficient;
  const auto t0 = Clock::now();
  TrimVariables x = initial_guess(c, 0.0);
  x.lambda = std::sqrt(CW / 2.0);  // 3.18 at mu = 0 with C_T = C_W
  x.alpha = x.theta1s = x.theta1c = 0.0;
  hubloads::HubLoads last;
  // C_T(theta_0) of the hover equilibrium at the case's discretization.
  auto thrust = [&](double theta0, double& CT) -> bool {
    ++res.response_evaluations;
    const response::ModalModel m = rotor.model(theta0, o.model, E, M);
    TrimVariables xt = x;
    xt.theta0 = theta0;
    const response::Controls ctl = trimmed_controls(xt, 0.0, c.rotor.blades);
    response::HoverOptions ho;
    const auto r = response::solve_hover(*m.model, ctl, ho, m.labels, m.weights);
    if (!r.converged) {
      res.failure = "hover equilibrium did not converge: " + r.failure;
      return false;
    }
    last = hover_hub_loads(c, *m.model, ctl, r.y0);
    CT = last.CT;
    if (o.verbose) std::cerr << fmt::format("  hover trim: theta0 {:.6f} deg, C_T/C_W - 1 = {:.3e}\n", theta0 * 180 / M_PI, CT / CW - 1);
    return std::isfinite(CT);
  };
  // Secant iteration on C_T(theta_0) - C_W; C_T is smooth and nearly linear in theta_0.
  double th0 = x.theta0, th1 = x.theta0 + 0.01, ct0 = 0, ct1 = 0;
  if (!thrust(th0, ct0) || !thrust(th1, ct1)) {
    res.x = x;
    return res;
  }
  res.residual_history.push_back(std::fabs(ct0 / CW - 1)), res.residual_history.push_back(std::fabs(ct1 / CW - 1));
  // Converged to 1e-3 of the tolerance: the secant step costs one equilibrium (~ms).
  while (std::fabs(ct1 - CW) / CW >= 1e-3 * o.tolerance) {
    if (res.response_evaluations >= o.max_evaluations || ct1 == ct0) {
      res.failure = fmt::format("hover trim: C_T/C_W - 1 = {:.3e} after {} equilibria", ct1 / CW - 1, res.response_evaluations);
      res.x = x;
      res.x.theta0 = th1;
      return res;
    }
    const double th2 = th1 - (ct1 - CW) * (th1 - th0) / (ct1 - ct0);
    th0 = th1, ct0 = ct1, th1 = th2;
    if (!thrust(th1, ct1)) {
      res.x = x;
      res.x.theta0 = th1;
      return res;
    }
    res.residual_history.push_back(std::fabs(ct1 / CW - 1));
  }
  x.theta0 = th1;
  res.x = x;
  const auto f = trim_residuals(c, 0.0, x, last);
  res.residuals = f;
  double n2 = 0;
  for (double v : f) n2 += v * v;
  res.residual_norm = std::sqrt(n2);
  res.CT = last.CT, res.CH = last.CH, res.CP = last.CP;
  res.converged = res.residual_norm < o.tolerance;
  if (!res.converged) res.failure = fmt::format("hover trim: scaled residual {:.3e} (hub moments or in-plane force)", res.residual_norm);
  res.time_reported_s = seconds_since(t0);
  return res;
}

}  // namespace hhc::trim
