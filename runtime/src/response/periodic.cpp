#include "hhc/response/periodic.hpp"

#include "hhc/response/augmented.hpp"
#include "hhc/response/branches.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "hhc/constants.hpp"
#include "hhc/parallel.hpp"
#include "hhc/response/cvode.hpp"
#include "hhc/response/floquet_integrator.hpp"
#include "hhc/response/harmonic_balance.hpp"
#include "hhc/response/unsteady.hpp"

namespace hhc::response {

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

std::vector<double> station_values(const FourierSeries* s, double psi) {
  if (!s || s->rows() == 0) return {};
  Eigen::VectorXd v;
  s->eval(psi, &v, nullptr, nullptr);
  return std::vector<double>(v.data(), v.data() + v.size());
}

}  // namespace

const char* to_string(PeriodicSolver s) {
  return s == PeriodicSolver::harmonic_balance ? "harmonic-balance" : "quasilinearization";
}

PeriodicSolver parse_periodic_solver(const std::string& name) {
  for (const auto s : {PeriodicSolver::quasilinearization, PeriodicSolver::harmonic_balance})
    if (name == to_string(s)) return s;
  throw std::invalid_argument("periodic solver: expected quasilinearization or harmonic-balance, got '" + name + "'");
}

std::vector<std::string> mode_labels(const structure::ModeSet& modes) {
  std::vector<std::string> l;
  for (const auto& m : modes.modes()) l.push_back(structure::to_string(m.dominant));
  return l;
}

std::vector<double> mode_weights(const structure::ModeSet& modes) {
  std::vector<double> w;
  // Potential energy per unit amplitude squared (generalized stiffness omega^2 M): the energy of a
  // component at its own frequency; comparable across flap, lag and torsion normalizations.
  for (const auto& m : modes.modes()) w.push_back(std::max(m.generalized_stiffness, 1e-12 * m.generalized_mass));
  return w;
}

int dominant_coordinate(const Eigen::VectorXcd& vec, int m, const std::vector<double>& weights) {
  auto wgt = [&](int i) { return i < static_cast<int>(weights.size()) ? weights[static_cast<std::size_t>(i)] : 1.0; };
  int k = 0;
  for (int i = 1; i < m; ++i)
    if (std::norm(vec(i)) * wgt(i) > std::norm(vec(k)) * wgt(k)) k = i;
  return k;
}

void linearize(const BladeModel& model, const Controls& c, const FourierSeries& ys, const FourierSeries* H,
               const FourierSeries* H_TS, double psi, JacobianMode mode, double fd_step, Eigen::MatrixXd& B,
               Eigen::VectorXd& f, double h_predictor) {
  const int m = model.modes();
  Eigen::VectorXd y, yd, ydd;
  ys.eval(psi, &y, &yd, &ydd);
  const std::vector<double> Hv = model.options().aero == AeroModel::typical_section ? station_values(H_TS, psi)
                                                                                    : station_values(H, psi);
  Evaluation ev;
  model.evaluate(y, yd, ydd, psi, c, Hv, mode == JacobianMode::analytic, ev, h_predictor);
  // Central differences of the same kernels, same linearization (H held).
  if (mode == JacobianMode::fd) finite_difference_jacobians(model, y, yd, ydd, psi, c, Hv, h_predictor, fd_step, ev);
  // R is linear in y**: solve R(y, y*, y**) = 0 exactly for the acceleration (3.24).
  Eigen::PartialPivLU<Eigen::MatrixXd> A(ev.R_ydd);
  const Eigen::VectorXd ydd_star = ydd - A.solve(ev.R);
  B.setZero(2 * m, 2 * m);
  B.topRightCorner(m, m).setIdentity();
  B.bottomLeftCorner(m, m) = -A.solve(ev.R_y);
  B.bottomRightCorner(m, m) = -A.solve(ev.R_yd);
  Eigen::VectorXd q(2 * m), F(2 * m);
  q << y, yd;
  F << yd, ydd_star;
  f = F - B * q;  // 3.29-3.31: q* = B q + f
}

std::vector<FloquetExponent> floquet_exponents(const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& Bbar,
                                               const std::vector<std::string>& labels,
                                               const std::vector<double>& /*weights: unused, see the header*/) {
  const int n = static_cast<int>(Phi.rows()), m = n / 2;
  Eigen::EigenSolver<Eigen::MatrixXd> es(Phi);
  Eigen::EigenSolver<Eigen::MatrixXd> eb(Bbar);
  const Eigen::VectorXcd L = es.eigenvalues();
  const Eigen::VectorXcd lb = eb.eigenvalues();
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  std::vector<FloquetExponent> out;
  std::vector<AugmentedExponent> id;
  label_exponents(es.eigenvectors(), m, 0, labels, {}, id);
  for (int j = 0; j < n; ++j) {
    FloquetExponent fe;
    const std::complex<double> Lj = L(j);
    fe.multiplier_abs = std::abs(Lj);
    fe.multiplier_arg = std::arg(Lj);
    fe.real = std::log(fe.multiplier_abs) / (2 * kPi);
    // Branch: the averaged-system eigenvalue whose multiplier exp(2 pi lambda) is closest.
    int best = -1;
    double bd = 1e300;
    for (int i = 0; i < n; ++i) {
      if (used[static_cast<std::size_t>(i)]) continue;
      const double d = std::abs(std::exp(2 * kPi * lb(i)) - Lj);
      if (d < bd) {
        bd = d;
        best = i;
      }
    }
    double imag = fe.multiplier_arg / (2 * kPi);
    if (best >= 0) {
      used[static_cast<std::size_t>(best)] = true;
      imag += std::round(lb(best).imag() - imag);
    }
    fe.imag = imag;
    // Identification by participation, one conjugate pair per vacuum mode (as the full
    // linearization's, label_exponents; docs/stability.md section 5).
    const AugmentedExponent& a = id[static_cast<std::size_t>(j)];
    fe.mode = a.mode;
    fe.dominant = a.dominant;
    fe.branch = a.branch;
    fe.shape = a.shape;
    out.push_back(fe);
  }
  // The physical branch per identified mode: nearest the averaged-system eigenvalues identified with
  // the same mode (branches.hpp; the global nearest multiplier above can pick another mode's branch
  // when a mode's multipliers lock, e.g. the first flap mode near 1/rev at mu 0.4).
  std::vector<AugmentedExponent> avg;
  label_exponents(eb.eigenvectors(), m, 0, labels, {}, avg);
  std::vector<FloquetExponent> averaged;
  for (int i = 0; i < n; ++i) {
    FloquetExponent a = avg[static_cast<std::size_t>(i)];
    a.real = lb(i).real();
    a.imag = lb(i).imag();
    averaged.push_back(a);
  }
  place_on_branches(out, averaged);
  std::stable_sort(out.begin(), out.end(), [](const FloquetExponent& a, const FloquetExponent& b) {
    if (a.mode != b.mode) return a.mode < b.mode;
    return a.imag > b.imag;
  });
  return out;
}

bool frozen_floquet(const BladeModel& model, const Controls& c, const FourierSeries& y, const FourierSeries* H,
                    const FourierSeries* H_TS, const ResponseOptions& opt, const std::vector<std::string>& labels,
                    FrozenFloquet& out) {
  const int NT = std::max(opt.tabulate, 4 * y.harmonics() + 1) | 1;
  std::vector<Eigen::MatrixXd> samples(static_cast<std::size_t>(NT));
  const auto t0 = std::chrono::steady_clock::now();
  // Independent linearizations, each into its own slot (on opt.threads threads; hhc/parallel.hpp).
  parallel_ranges(opt.threads, NT, [&](int begin, int end) {
    Eigen::VectorXd f;
    for (int j = begin; j < end; ++j)
      linearize(model, c, y, H, H_TS, 2 * kPi * j / NT, opt.jacobian, opt.fd_step, samples[static_cast<std::size_t>(j)], f);
  });
  out.linearizations = NT;
  out.time_linearize_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const PeriodicMatrix Bt = PeriodicMatrix::from_samples(samples);
  MonodromyOptions mo;
  mo.tolerance = opt.floquet_tolerance;
  MonodromyInfo info;
  out.transition = monodromy_magnus4(Bt, mo, &info);
  out.steps = info.steps;
  out.error_estimate = info.error_estimate;
  if (!info.converged) {
    out.failure = "Floquet monodromy: Magnus error estimate " + std::to_string(info.error_estimate) + " above " +
                  std::to_string(mo.tolerance) + " at " + std::to_string(info.steps) + " steps";
    return false;
  }
  out.floquet = floquet_exponents(out.transition, Bt.mean(), labels);
  return true;
}

namespace {

struct OdeData {
  const BladeModel* model;
  const Controls* controls;
  const FourierSeries* y;
  const FourierSeries* H;
  const FourierSeries* H_TS;
  JacobianMode mode;
  double fd_step;
  double h_predictor;
  int n;
  int threads;  // of the table's linearizations (ResponseOptions::threads)
  long rhs = 0;
  long period_steps = 0;  // DOP853 steps of all passes (PeriodIntegrator::dop853)
  double jac_time = 0.0;
  Eigen::MatrixXd B;
  Eigen::VectorXd f;
  // Trigonometric table of [B f] (n x (n + 1)) over one period: columns a0, a1, b1, a2, b2, ...
  int table_n = 0;
  std::vector<Eigen::MatrixXd> table;
  LocalTrigGrid grid;  // the table on 4 x table_n azimuths, for the DOP853 stages (build_grid)
  std::vector<Eigen::MatrixXd> slots;  // [B f] at each tabulated azimuth

  void build_table(int N) {
    table_n = N;
    const int nh = (N - 1) / 2;
    table.assign(static_cast<std::size_t>(2 * nh + 1), Eigen::MatrixXd::Zero(n, n + 1));
    // The N linearizations are independent: on `threads` threads, each azimuth into its own slot
    // [B f]; the Fourier sums below run afterwards in the serial order (the same bits for any count).
    slots.resize(static_cast<std::size_t>(N));
    const auto t0 = Clock::now();
    parallel_ranges(threads, N, [&](int begin, int end) {
      Eigen::MatrixXd Bj;
      Eigen::VectorXd fj;
      for (int j = begin; j < end; ++j) {
        const double psi = 2 * kPi * j / N;
        linearize(*model, *controls, *y, H, H_TS, psi, mode, fd_step, Bj, fj, h_predictor);
        Eigen::MatrixXd& Bf = slots[static_cast<std::size_t>(j)];
        Bf.resize(n, n + 1);
        Bf.leftCols(n) = Bj;
        Bf.col(n) = fj;
      }
    });
    jac_time += seconds(t0);
    rhs += N;
    for (int j = 0; j < N; ++j) {
      const double psi = 2 * kPi * j / N;
      const Eigen::MatrixXd& Bf = slots[static_cast<std::size_t>(j)];
      table[0] += Bf / N;
      for (int h = 1; h <= nh; ++h) {
        table[static_cast<std::size_t>(2 * h - 1)] += Bf * (2.0 * std::cos(h * psi) / N);
        table[static_cast<std::size_t>(2 * h)] += Bf * (2.0 * std::sin(h * psi) / N);
      }
    }
  }
  void build_grid() {
    Eigen::MatrixXd C(static_cast<Eigen::Index>(n) * (n + 1), static_cast<Eigen::Index>(table.size()));
    for (std::size_t k = 0; k < table.size(); ++k)
      C.col(static_cast<Eigen::Index>(k)) = Eigen::Map<const Eigen::VectorXd>(table[k].data(), C.rows());
    grid.build(C);
  }
  void eval_table(double psi) {
    Eigen::MatrixXd Bf = table[0];
    const int nh = (table_n - 1) / 2;
    for (int h = 1; h <= nh; ++h)
      Bf += table[static_cast<std::size_t>(2 * h - 1)] * std::cos(h * psi) + table[static_cast<std::size_t>(2 * h)] * std::sin(h * psi);
    B = Bf.leftCols(n);
    f = Bf.col(n);
  }
};

// Z = [p (n), Phi columns (n x n)]: p* = B p + f, Phi* = B Phi.
int rhs(double t, const double* Z, double* Zd, void* user) {
  auto* d = static_cast<OdeData*>(user);
  if (d->table_n > 0) {
    d->eval_table(t);
  } else {
    const auto t0 = Clock::now();
    linearize(*d->model, *d->controls, *d->y, d->H, d->H_TS, t, d->mode, d->fd_step, d->B, d->f, d->h_predictor);
    d->jac_time += seconds(t0);
    ++d->rhs;
  }
  const int n = d->n;
  Eigen::Map<const Eigen::MatrixXd> z(Z, n, n + 1);
  Eigen::Map<Eigen::MatrixXd> zd(Zd, n, n + 1);
  zd.noalias() = d->B * z;
  zd.col(0) += d->f;
  for (int i = 0; i < zd.size(); ++i)
    if (!std::isfinite(zd.data()[i])) return 1;  // recoverable failure: CVODE reduces the step
  return 0;
}

// Sample the downwash of iterate y at N azimuths: per-station Q (rows) and its Fourier series.
void downwash(const BladeModel& model, const Controls& c, const FourierSeries& y, const FourierSeries* H,
              const FourierSeries* H_TS, int N, int nh, FourierSeries& Q, double h_predictor, int threads) {
  const int ns = static_cast<int>(model.stations().size());
  Eigen::MatrixXd samples(ns, N);
  // Independent evaluations, each azimuth into its own column (on `threads` threads).
  parallel_ranges(threads, N, [&](int begin, int end) {
    Evaluation ev;
    Eigen::VectorXd a, ad, add;
    for (int j = begin; j < end; ++j) {
      const double psi = 2 * kPi * j / N;
      y.eval(psi, &a, &ad, &add);
      const auto Hv = model.options().aero == AeroModel::typical_section ? station_values(H_TS, psi) : station_values(H, psi);
      // Q alone (the aerodynamic kernel; bitwise the Q of the residual evaluation, test_response.cpp).
      model.evaluate_downwash(a, ad, add, psi, c, Hv, ev, h_predictor);
      for (int s = 0; s < ns; ++s) samples(s, j) = ev.stations[static_cast<std::size_t>(s)].Q;
    }
  });
  Q = fourier_fit(samples, nh);
}

}  // namespace

double next_rtol(const ResponseResult& result, const ResponseOptions& options) {
  // No iteration yet, or harmonic balance (no integration, rtol 0): the tightest.
  if (result.history.empty() || !(result.history.back().rtol > 0.0)) return options.rtol_min;
  const IterationRecord& last = result.history.back();
  return std::clamp(0.01 * last.norm, options.rtol_min, last.rtol);
}

ResponseResult solve_periodic(const BladeModel& model, const Controls& controls, const ResponseOptions& opt,
                              const std::vector<std::string>& labels, const FourierSeries* initial,
                              const std::vector<double>& weights) {
  if (opt.solver == PeriodicSolver::harmonic_balance)
    return solve_harmonic_balance(model, controls, opt, labels, initial, weights);
  const auto t_start = Clock::now();
  const int m = model.modes(), n = 2 * m, nh = opt.harmonics, N = std::max(opt.azimuth_samples, 2 * nh + 2);
  ResponseResult res;
  res.y = initial ? *initial : FourierSeries::zero(m, nh);
  if (res.y.rows() != m || res.y.harmonics() != nh) res.y = FourierSeries::zero(m, nh);
  const int ns = static_cast<int>(model.stations().size());
  // k = U_y0''/bR at each station (constant portion of U_y'': x0 + e1, Eqn 4.57).
  Eigen::VectorXd kst(ns);
  for (int s = 0; s < ns; ++s) kst(s) = (model.stations()[static_cast<std::size_t>(s)].x0 + model.e1()) / model.bR();
  const int ts = model.typical_station();
  const double k_ts = (model.stations()[static_cast<std::size_t>(ts)].x0 + model.e1()) / model.bR();

  FourierSeries HQ;  // [H; Q_f]: the H predictor's inputs
  const bool predictor = model.options().aero == AeroModel::unsteady && opt.h_predictor != 0.0;
  OdeData data{&model, &controls, &res.y, predictor ? &HQ : &res.H, &res.H_TS, opt.jacobian, opt.fd_step,
               predictor ? opt.h_predictor : 0.0, n, opt.threads, 0, 0, 0.0, {}, {}, 0, {}, {}, {}};
  // CVODE only where it integrates (no table, or PeriodIntegrator::cvode): created at its first period.
  std::unique_ptr<AdamsIntegrator> cvp;
  auto reset_Z = [&]() {
    Eigen::Map<Eigen::MatrixXd> z(cvp->state(), n, n + 1);
    z.setZero();
    z.rightCols(n).setIdentity();
  };
  double rtol = opt.rtol_start;
  Eigen::MatrixXd Phi(n, n);
  // One period of the transition matrix and the particular solution (3.29, 3.32), sampled at N azimuths.
  auto integrate = [&](double tol, std::vector<Eigen::MatrixXd>& Zs, Eigen::MatrixXd& PhiOut,
                       Eigen::VectorXd& p2pi) -> bool {
    if (opt.tabulate > 0) data.build_table(opt.tabulate | 1);
    if (opt.tabulate > 0 && opt.period_integrator == ResponseOptions::PeriodIntegrator::dop853) {
      data.build_grid();
      MonodromyOptions mo;
      mo.tolerance = tol;
      // The first pair's fine pass at no fewer than N steps (one per sample) and, for a stiff blade,
      // enough that h times the spectral radius of the psi-averaged B is at most 2 (inside the explicit
      // method's stability region; the step doubling then controls the error).
      mo.max_steps = 1 << 13;  // h = 7.7e-4 rad: beyond it the iterate, not the step, is the problem
      const Eigen::MatrixXd& Bmean = data.table[0];
      const double rho = Bmean.allFinite() ? Bmean.leftCols(n).eigenvalues().cwiseAbs().maxCoeff() : 0.0;
      const double stable = std::isfinite(rho) ? std::ceil(2 * kPi * rho / 2.0 / 2.0) : 0.0;
      mo.initial_steps = std::max(N / 2, static_cast<int>(std::min(stable, static_cast<double>(mo.max_steps))));
      AffinePeriod ap = affine_period_dop853(
          [&data](double psi, Eigen::MatrixXd& Bf) { data.grid.eval(psi, Bf.data()); }, n, N, mo, opt.threads);
      if (!ap.info.converged) {
        std::ostringstream msg;
        msg << std::setprecision(3) << "DOP853 period: ";
        if (ap.info.steps == 0)
          msg << "more than " << mo.max_steps << " steps needed for stability (spectral radius " << rho << ")";
        else if (std::isfinite(ap.info.error_estimate))
          msg << "error estimate " << ap.info.error_estimate << " above " << tol << " at " << ap.info.steps << " steps";
        else
          msg << "the transition matrix is not finite at " << ap.info.steps << " steps (a diverging iterate)";
        res.failure = msg.str();
        return false;
      }
      Zs = std::move(ap.samples);
      PhiOut = ap.end.rightCols(n);
      p2pi = ap.end.col(0);
      data.period_steps += ap.info.total_steps;
      return true;
    }
    if (!cvp) {
      cvp = std::make_unique<AdamsIntegrator>(static_cast<long>(n) * (n + 1), rhs, &data);
      reset_Z();
      cvp->init(0.0, 200000);
    }
    AdamsIntegrator& cv = *cvp;
    reset_Z();
    cv.reinit(0.0);
    cv.set_tolerances(tol, tol * 1e-3);
    Zs.assign(static_cast<std::size_t>(N), Eigen::MatrixXd());
    for (int j = 0; j <= N; ++j) {
      const double tout = 2 * kPi * j / N;
      if (j > 0) {
        double t = 0;
        const CvodeStep step = cv.advance(tout, &t);
        if (!step.ok()) {
          res.failure = "CVODE failed (" + step.describe() + ") at psi = " + std::to_string(tout);
          return false;
        }
      }
      if (j < N) Zs[static_cast<std::size_t>(j)] = Eigen::Map<Eigen::MatrixXd>(cv.state(), n, n + 1);
    }
    Eigen::Map<Eigen::MatrixXd> zT(cv.state(), n, n + 1);
    PhiOut = zT.rightCols(n);
    p2pi = zT.col(0);
    return true;
  };
  FourierSeries Qs;
  for (int it = 1; it <= opt.max_iterations; ++it) {
    // Augmented states from the previous iterate's downwash history (section 4.3.4).
    if (model.options().aero == AeroModel::unsteady) {
      downwash(model, controls, res.y, data.H, &res.H_TS, N, nh, Qs, data.h_predictor, opt.threads);
      res.H = h_from_q(Qs, kst);
      res.Q = Qs;
      HQ.c.resize(2 * ns, Qs.c.cols());
      HQ.c << res.H.c, Qs.c;
    } else if (model.options().aero == AeroModel::typical_section) {
      downwash(model, controls, res.y, &res.H, &res.H_TS, N, nh, Qs, 0.0, opt.threads);
      res.Q = Qs;
      FourierSeries qts{Qs.c.row(ts)};
      Eigen::VectorXd kk(1);
      kk(0) = k_ts;
      FourierSeries hts = h_from_q(qts, kk);
      res.H_TS = FourierSeries{Eigen::MatrixXd(2, qts.c.cols())};
      res.H_TS.c.row(0) = hts.c.row(0);
      res.H_TS.c.row(1) = qts.c.row(0);
    }
    Eigen::VectorXd p2pi;
    std::vector<Eigen::MatrixXd> Zs;
    const long steps_before = data.period_steps;
    if (!integrate(rtol, Zs, Phi, p2pi)) break;
    Eigen::MatrixXd samples(m, N);
    // Periodicity (3.33): (I - Phi) q(0) = p(2 pi).
    Eigen::FullPivLU<Eigen::MatrixXd> lu(Eigen::MatrixXd::Identity(n, n) - Phi);
    if (lu.rank() < n) {
      res.failure = "periodicity condition singular: a Floquet multiplier equals 1";
      break;
    }
    const Eigen::VectorXd q0 = lu.solve(p2pi);
    for (int j = 0; j < N; ++j) {
      const Eigen::MatrixXd& zj = Zs[static_cast<std::size_t>(j)];
      samples.col(j) = (zj.rightCols(n) * q0 + zj.col(0)).head(m);
    }
    FourierSeries ynew = fourier_fit(samples, nh);
    IterationRecord rec;
    rec.rtol = rtol;
    rec.period_steps = data.period_steps - steps_before;
    const Eigen::MatrixXd M1 = res.y.magnitudes(), M2 = ynew.magnitudes();
    rec.norm = (M2 - M1).norm();  // Eqn 3.38
    const double S1 = M1.sum(), S2 = M2.sum();
    rec.sum_change_percent = S2 != 0.0 ? std::fabs((S2 - S1) / S2) * 100 : std::fabs(S2 - S1) * 100;  // 3.36, 3.37
    res.history.push_back(rec);
    res.y = ynew;
    res.iterations = it;
    if (opt.verbose) {
      std::cerr << "  iteration " << it << ": norm " << rec.norm << ", sum change " << rec.sum_change_percent
                << " %, rtol " << rtol;
      if (rec.period_steps > 0) std::cerr << ", DOP853 steps " << rec.period_steps;
      std::cerr << "\n";
    }
    if (!std::isfinite(rec.norm)) {
      res.failure = "iterate is not finite";
      break;
    }
    const bool conv = opt.convergence == Convergence::norm ? rec.norm < opt.tolerance : rec.sum_change_percent < opt.delta;
    rtol = next_rtol(res, opt);  // tightened as the iterations proceed (section 3.4.2)
    if (conv) {
      res.converged = true;
      break;
    }
  }
  if (!res.converged && res.failure.empty())
    res.failure = "no convergence in " + std::to_string(opt.max_iterations) + " iterations";
  if (res.converged && opt.floquet && predictor) {
    // Stability with the frozen-H linearization (the report's, section 3.4.1), about the converged
    // iterate: one more period with the predictor off.
    data.H = &res.H;
    data.h_predictor = 0.0;
    std::vector<Eigen::MatrixXd> Zs;
    Eigen::VectorXd p2pi;
    if (!integrate(rtol, Zs, Phi, p2pi)) res.converged = false;
  }
  res.transition = Phi;
  if (res.converged && opt.floquet) {
    // Averaged system for the frequency branches.
    Eigen::MatrixXd Bbar = Eigen::MatrixXd::Zero(n, n);
    const int NB = 16;
    std::vector<Eigen::MatrixXd> Bs(static_cast<std::size_t>(NB));
    parallel_ranges(opt.threads, NB, [&](int begin, int end) {
      Eigen::VectorXd f;
      for (int j = begin; j < end; ++j)
        linearize(model, controls, res.y, &res.H, &res.H_TS, 2 * kPi * j / NB, opt.jacobian, opt.fd_step,
                  Bs[static_cast<std::size_t>(j)], f);
    });
    for (int j = 0; j < NB; ++j) Bbar += Bs[static_cast<std::size_t>(j)] / NB;  // the serial order
    res.floquet = floquet_exponents(Phi, Bbar, labels, weights);
  }
  res.rhs_evaluations = data.rhs;
  res.time_jacobian_s = data.jac_time;
  res.time_total_s = seconds(t_start);
  return res;
}

}  // namespace hhc::response
