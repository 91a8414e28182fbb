#include "hhc/response/harmonic_balance.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <iostream>
#include <stdexcept>
#include <string>

#include "hhc/parallel.hpp"
#include "hhc/response/floquet_integrator.hpp"
#include "hhc/response/unsteady.hpp"

namespace hhc::response {

int default_collocation_points(int harmonics) { return std::max(16, 3 * harmonics + 1); }

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// Trigonometric matrices of the collocation: E(c, j) = basis function c at psi_j (c = 0: 1,
// 2h - 1: cos h psi, 2h: sin h psi), E1 and E2 its first and second psi derivatives, D the discrete
// Fourier projection (D E^T = I for Nc > 2 NH).
struct Basis {
  int nh = 0, nc = 0, N = 0;
  Eigen::MatrixXd E, E1, E2, D;
  Basis(int nh_, int N_) : nh(nh_), nc(2 * nh_ + 1), N(N_), E(nc, N_), E1(nc, N_), E2(nc, N_), D(nc, N_) {
    for (int j = 0; j < N; ++j) {
      const double psi = 2 * M_PI * j / N;
      E(0, j) = 1.0, E1(0, j) = 0.0, E2(0, j) = 0.0;
      for (int h = 1; h <= nh; ++h) {
        const double c = std::cos(h * psi), s = std::sin(h * psi), dh = h;
        E(2 * h - 1, j) = c, E(2 * h, j) = s;
        E1(2 * h - 1, j) = -dh * s, E1(2 * h, j) = dh * c;
        E2(2 * h - 1, j) = -dh * dh * c, E2(2 * h, j) = -dh * dh * s;
      }
    }
    D = E * (2.0 / N);
    D.row(0) = E.row(0) / N;
  }
};

// The harmonic map Q -> H of the augmented states at k = U_y0''/bR (Eqns 4.56-4.66), on the
// coefficients [a0, a_c1, a_s1, ...]: the same as h_from_q.
Eigen::MatrixXd h_operator(int nh, double k) {
  Eigen::MatrixXd Hop = Eigen::MatrixXd::Zero(2 * nh + 1, 2 * nh + 1);
  Hop(0, 0) = 0.5;  // Eqn 4.64
  for (int n = 1; n <= nh; ++n) {
    const std::complex<double> t = h_over_q(n, k);
    // q = a - i b, h = t q: H_c = Re h, H_s = -Im h.
    Hop(2 * n - 1, 2 * n - 1) = t.real();
    Hop(2 * n - 1, 2 * n) = t.imag();
    Hop(2 * n, 2 * n - 1) = -t.imag();
    Hop(2 * n, 2 * n) = t.real();
  }
  return Hop;
}

}  // namespace

namespace detail {

// The collocation of one model at NH harmonics and N azimuths, shared by the Newton solver and
// HarmonicBalanceEquations: a pass over the azimuths at Y with given H samples (residual samples,
// downwash samples and, on request, the Jacobians at each azimuth), the H samples implied by the
// downwash of the last pass, and the Jacobian of the projected equations d Rc / d Y.
struct Collocation {
  Collocation(const BladeModel& md, int nh_, int N_)
      : model(md), m(md.modes()), nh(nh_), nc(2 * nh_ + 1), N(N_), nx(md.modes() * (2 * nh_ + 1)), B(nh_, N_) {
    const AeroModel aero = model.options().aero;
    const bool aerodynamics = model.options().aerodynamics;
    unsteady = aero == AeroModel::unsteady && aerodynamics;
    ts_model = aero == AeroModel::typical_section && aerodynamics;
    ns = static_cast<int>(model.stations().size());
    ts = model.typical_station();
    if (unsteady)
      for (int s = 0; s < ns; ++s) W.push_back(B.E.transpose() * h_operator(nh, k_of(s)) * B.D);
    if (ts_model) {
      W.push_back(B.E.transpose() * h_operator(nh, k_of(ts)) * B.D);
      Wq = B.E.transpose() * B.D;
    }
    nH = unsteady ? ns : ts_model ? 2 : 0;  // rows of the H samples
    Rs.resize(m, N), Qs.resize(std::max(ns, 1), N), Mj.resize(m, nx), Hstar.resize(nH, N);
    Ry.resize(static_cast<std::size_t>(N)), Ryd.resize(static_cast<std::size_t>(N)), Rydd.resize(static_cast<std::size_t>(N));
    RH.resize(static_cast<std::size_t>(N));
    Qy.resize(static_cast<std::size_t>(N)), Qyd.resize(static_cast<std::size_t>(N)), Qydd.resize(static_cast<std::size_t>(N));
  }
  double k_of(int s) const { return (model.stations()[static_cast<std::size_t>(s)].x0 + model.e1()) / model.bR(); }

  const BladeModel& model;
  int m, nh, nc, N, nx;
  Basis B;
  bool unsteady = false, ts_model = false;
  int ns = 0, ts = 0, nH = 0;
  // Collocation-to-collocation maps: H_s(psi_j) = sum_k W_s(j, k) Q_s(psi_k); Q_TS = Wq Q_ts (the fit).
  std::vector<Eigen::MatrixXd> W;
  Eigen::MatrixXd Wq;
  Eigen::MatrixXd Rs, Qs, Mj, Hstar;
  std::vector<Eigen::MatrixXd> Ry, Ryd, Rydd, RH, Qy, Qyd, Qydd;
  std::vector<Eigen::MatrixXd> dH;  // dH/dY at each azimuth, per H row (N x nx), from the last jacobian()
  long evaluations = 0;
  int threads = 1;  // of the collocation azimuths' evaluations (ResponseOptions::threads)

  // One pass over the collocation azimuths at Y with the H samples Hold. The N evaluations are
  // independent: on `threads` threads (hhc/parallel.hpp), each azimuth writing only its own column
  // and slots, with the same arithmetic as one thread.
  void pass(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& Hold, const Controls& controls, bool jac) {
    parallel_ranges(threads, N, [&](int begin, int end) {
      Evaluation ev;
      ParameterJacobians pj;
      Eigen::VectorXd y, yd, ydd;
      std::vector<double> Hv;
      for (int j = begin; j < end; ++j) {
        const double psi = 2 * M_PI * j / N;
        y.noalias() = Y * B.E.col(j);
        yd.noalias() = Y * B.E1.col(j);
        ydd.noalias() = Y * B.E2.col(j);
        Hv.assign(Hold.col(j).data(), Hold.col(j).data() + nH);
        model.evaluate(y, yd, ydd, psi, controls, Hv, jac, ev, 0.0, jac ? &pj : nullptr);
        Rs.col(j) = ev.R;
        for (int s = 0; s < ns; ++s) Qs(s, j) = ev.stations[static_cast<std::size_t>(s)].Q;
        if (!jac) continue;
        Ry[static_cast<std::size_t>(j)] = ev.R_y;
        Ryd[static_cast<std::size_t>(j)] = ev.R_yd;
        Rydd[static_cast<std::size_t>(j)] = ev.R_ydd;
        RH[static_cast<std::size_t>(j)] = unsteady ? pj.R_H : ts_model ? pj.R_TS : Eigen::MatrixXd();
        Qy[static_cast<std::size_t>(j)] = pj.Q_y;
        Qyd[static_cast<std::size_t>(j)] = pj.Q_yd;
        Qydd[static_cast<std::size_t>(j)] = pj.Q_ydd;
      }
    });
    evaluations += N;
  }
  // H samples implied by the Q samples of the last pass (into Hstar).
  void implied_h() {
    if (unsteady)
      for (int s = 0; s < ns; ++s) Hstar.row(s) = Qs.row(s) * W[static_cast<std::size_t>(s)].transpose();
    if (ts_model) {
      Hstar.row(0) = Qs.row(ts) * W[0].transpose();
      Hstar.row(1) = Qs.row(ts) * Wq.transpose();
    }
  }
  // Jacobian d Rc / d Y of the last pass with Jacobians, Y vectorized column-major (x[k + m c] = Y(k, c));
  // also dH (dH/dY per H row).
  void jacobian(Eigen::MatrixXd& J) {
    J.setZero(nx, nx);
    dH.assign(static_cast<std::size_t>(nH), Eigen::MatrixXd());
    if (nH > 0) {
      const int qrows = unsteady ? ns : 1;
      for (int r = 0; r < qrows; ++r) {
        const int s = unsteady ? r : ts;
        Eigen::MatrixXd Z(N, nx);  // d Q_s(psi_k) / dY
        for (int k = 0; k < N; ++k)
          for (int c = 0; c < nc; ++c)
            Z.block(k, c * m, 1, m) = Qy[static_cast<std::size_t>(k)].row(s) * B.E(c, k) +
                                      Qyd[static_cast<std::size_t>(k)].row(s) * B.E1(c, k) +
                                      Qydd[static_cast<std::size_t>(k)].row(s) * B.E2(c, k);
        if (unsteady) {
          dH[static_cast<std::size_t>(s)].noalias() = W[static_cast<std::size_t>(s)] * Z;
        } else {
          dH[0].noalias() = W[0] * Z;
          dH[1].noalias() = Wq * Z;
        }
      }
    }
    for (int j = 0; j < N; ++j) {
      for (int c = 0; c < nc; ++c)
        Mj.middleCols(c * m, m) = Ry[static_cast<std::size_t>(j)] * B.E(c, j) + Ryd[static_cast<std::size_t>(j)] * B.E1(c, j) +
                                  Rydd[static_cast<std::size_t>(j)] * B.E2(c, j);
      for (int r = 0; r < nH; ++r) Mj.noalias() += RH[static_cast<std::size_t>(j)].col(r) * dH[static_cast<std::size_t>(r)].row(j);
      for (int c = 0; c < nc; ++c) J.middleRows(c * m, m) += B.D(c, j) * Mj;
    }
  }
};

}  // namespace detail

ResponseResult solve_harmonic_balance(const BladeModel& model, const Controls& controls, const ResponseOptions& opt,
                                      const std::vector<std::string>& labels, const FourierSeries* initial,
                                      const std::vector<double>& /*weights: unused (identification by participation)*/) {
  const auto t_start = Clock::now();
  const int m = model.modes(), nh = opt.harmonics, nc = 2 * nh + 1;
  const int N = opt.collocation > 0 ? opt.collocation : default_collocation_points(nh);
  ResponseResult res;
  if (N <= 2 * nh) {
    res.failure = "harmonic balance needs more than 2 NH collocation azimuths (" + std::to_string(N) + " for NH = " +
                  std::to_string(nh) + ")";
    return res;
  }
  detail::Collocation col(model, nh, N);
  col.threads = opt.threads;
  const Basis& B = col.B;
  const bool unsteady = col.unsteady, ts_model = col.ts_model;
  const int ns = col.ns, ts = col.ts, nH = col.nH;
  auto k_of = [&](int s) { return col.k_of(s); };

  Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(m, nc);
  if (initial && initial->rows() == m && initial->harmonics() == nh) Y = initial->c;
  Eigen::MatrixXd Hold = Eigen::MatrixXd::Zero(nH, N);  // H used by the evaluation at each azimuth
  if (ts_model) Hold.row(1).setOnes();                  // Q_TS = 1: no lift deficiency before the first pass
  bool h_initialized = false;

  const int nx = m * nc;
  Eigen::MatrixXd J(nx, nx);
  Eigen::MatrixXd& Rs = col.Rs;
  Eigen::MatrixXd& Qs = col.Qs;
  Eigen::MatrixXd& Hstar = col.Hstar;
  std::vector<Eigen::MatrixXd>& RH = col.RH;
  double jac_time = 0.0;
  auto magnitudes = [&](const Eigen::MatrixXd& c) { return FourierSeries{c}.magnitudes(); };

  // One pass over the collocation azimuths at Y with the H samples Hold.
  auto pass = [&](bool jac) {
    const auto t0 = Clock::now();
    col.pass(Y, Hold, controls, jac);
    res.model_evaluations = col.evaluations;
    jac_time += seconds(t0);
  };
  // H samples implied by the Q samples of the last pass.
  auto implied_h = [&]() { col.implied_h(); };

  // Backtracking (lazy, so a good Newton step costs nothing extra): the residual of an iterate is
  // known only at the next Jacobian pass; when it is not finite or larger than the residual before
  // the step, the step is taken back and retried at half the length (at most kHalvings times).
  // Without it the first full step from Y = 0 diverged on the typical-section OH-6A (residual 0.019 ->
  // 4e12). A rejected step is not an iteration (nor in the history) but uses up one of the
  // max_iterations Jacobian passes (its model evaluations are counted).
  constexpr int kHalvings = 20;
  double prev_residual = -1.0, alpha = 1.0;
  int halvings = 0;
  Eigen::MatrixXd Y_prev, dY_prev, Hstar_prev, dHdx_prev;  // the last step, for taking it back
  for (int it = 1; it <= opt.max_iterations; ++it) {
    if (nH > 0 && !h_initialized) {
      // H consistent with the starting Y before the first Newton step.
      pass(false);
      implied_h();
      Hold = Hstar;
      h_initialized = true;
    }
    pass(true);
    implied_h();
    // Residual with the H implied by this Y (the loads are affine in H for the unsteady model, so the
    // correction is exact there; for the typical section it is the first-order term, and Hold equals
    // the implied H at convergence either way).
    Eigen::MatrixXd Rt = Rs;
    if (nH > 0)
      for (int j = 0; j < N; ++j) Rt.col(j) += RH[static_cast<std::size_t>(j)] * (Hstar.col(j) - Hold.col(j));
    const Eigen::MatrixXd Rc = Rt * B.D.transpose();  // m x nc: the harmonic balance equations
    const double residual = Rc.cwiseAbs().maxCoeff();
    if (prev_residual >= 0.0 && !(residual <= prev_residual) && residual > 1e-13) {
      if (halvings == kHalvings) {
        res.failure = "harmonic balance: no decrease of the residual along the Newton step (" +
                      std::to_string(kHalvings) + " halvings)";
        break;
      }
      ++halvings;
      alpha *= 0.5;
      Y = Y_prev + alpha * dY_prev;
      if (nH > 0) Hold = Hstar_prev + alpha * dHdx_prev;
      if (opt.verbose)
        std::cerr << "  Newton iteration " << it << ": residual " << residual << " above " << prev_residual
                  << ", step taken back and halved (length " << alpha << ")\n";
      continue;
    }
    alpha = 1.0;
    halvings = 0;
    // Jacobian d Rc / d Y, Y vectorized column-major (x[k + m c] = Y(k, c)); dH/dY at each azimuth.
    col.jacobian(J);
    const std::vector<Eigen::MatrixXd>& dH = col.dH;
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(J);
    const Eigen::VectorXd rhs = -Eigen::Map<const Eigen::VectorXd>(Rc.data(), nx);
    const Eigen::VectorXd dx = lu.solve(rhs);
    const Eigen::MatrixXd dY = Eigen::Map<const Eigen::MatrixXd>(dx.data(), m, nc);
    IterationRecord rec;
    rec.residual = residual;
    const Eigen::MatrixXd M1 = magnitudes(Y);
    Y_prev = Y;
    dY_prev = dY;
    Y += dY;
    const Eigen::MatrixXd M2 = magnitudes(Y);
    rec.norm = (M2 - M1).norm();  // Eqn 3.38, between successive Newton iterates
    const double S1 = M1.sum(), S2 = M2.sum();
    rec.sum_change_percent = S2 != 0.0 ? std::fabs((S2 - S1) / S2) * 100 : std::fabs(S2 - S1) * 100;
    res.history.push_back(rec);
    ++res.iterations;
    // The H samples at the new Y to first order (exact to O(dY^2): quadratic convergence).
    if (nH > 0) {
      Hstar_prev = Hstar;
      dHdx_prev.resize(nH, N);
      for (int r = 0; r < nH; ++r) dHdx_prev.row(r) = (dH[static_cast<std::size_t>(r)] * dx).transpose();
      Hold = Hstar + dHdx_prev;
    }
    if (opt.verbose)
      std::cerr << "  Newton iteration " << it << ": residual " << residual << ", norm " << rec.norm << ", sum change "
                << rec.sum_change_percent << " %\n";
    if (!std::isfinite(rec.norm) || !Y.allFinite()) {
      res.failure = "iterate is not finite";
      break;
    }
    prev_residual = residual;
    const bool conv = opt.convergence == Convergence::norm ? rec.norm < opt.tolerance : rec.sum_change_percent < opt.delta;
    if (conv) {
      res.converged = true;
      break;
    }
  }
  (void)prev_residual;
  if (!res.converged && res.failure.empty())
    res.failure = "no convergence in " + std::to_string(opt.max_iterations) + " Newton passes";
  res.y = FourierSeries{Y};
  // The unsteady quantities of the converged response: Q fitted from the Nc samples, H by the
  // augmented-state filter (what the equations used).
  if (nH > 0) {
    pass(false);
    const FourierSeries Qf{Qs.topRows(ns) * B.D.transpose()};
    res.Q = Qf;
    if (unsteady) {
      Eigen::VectorXd k(ns);
      for (int s = 0; s < ns; ++s) k(s) = k_of(s);
      res.H = h_from_q(Qf, k);
    } else if (ts_model) {
      FourierSeries qts{Qf.c.row(ts)};
      Eigen::VectorXd kk(1);
      kk(0) = k_of(ts);
      const FourierSeries hts = h_from_q(qts, kk);
      res.H_TS = FourierSeries{Eigen::MatrixXd(2, nc)};
      res.H_TS.c.row(0) = hts.c.row(0);
      res.H_TS.c.row(1) = qts.c.row(0);
    }
  }
  if (res.converged && opt.floquet) {
    // Frozen-H linearization q* = B(psi) q + f about the converged response (as the
    // quasilinearization's Floquet analysis), tabulated, monodromy by Magnus 4: frozen_floquet.
    FrozenFloquet fz;
    const bool ok = frozen_floquet(model, controls, res.y, &res.H, &res.H_TS, opt, labels, fz);
    res.rhs_evaluations += fz.linearizations;
    jac_time += fz.time_linearize_s;
    res.transition = fz.transition;
    res.floquet_steps = fz.steps;
    res.floquet_error_estimate = fz.error_estimate;
    if (!ok) {
      res.converged = false;
      res.failure = fz.failure;
    } else {
      res.floquet = fz.floquet;
    }
  }
  res.time_jacobian_s = jac_time;
  res.time_total_s = seconds(t_start);
  return res;
}

HarmonicBalanceEquations::HarmonicBalanceEquations(const BladeModel& model, int harmonics, int collocation,
                                                   int threads) {
  const int N = collocation > 0 ? collocation : default_collocation_points(harmonics);
  if (N <= 2 * harmonics) throw std::invalid_argument("harmonic balance needs more than 2 NH collocation azimuths");
  if (model.options().aero == AeroModel::typical_section && model.options().aerodynamics)
    throw std::invalid_argument("HarmonicBalanceEquations: the typical-section model is not supported");
  col_ = std::make_unique<detail::Collocation>(model, harmonics, N);
  col_->threads = threads;
}

HarmonicBalanceEquations::~HarmonicBalanceEquations() = default;

long HarmonicBalanceEquations::model_evaluations() const { return col_->evaluations; }

Eigen::MatrixXd HarmonicBalanceEquations::residual(const Eigen::MatrixXd& Y, const Controls& controls,
                                                   Eigen::MatrixXd* jacobian) {
  detail::Collocation& c = *col_;
  if (Y.rows() != c.m || Y.cols() != c.nc) throw std::invalid_argument("HarmonicBalanceEquations: Y has the wrong shape");
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(c.nH, c.N);
  if (c.nH > 0) {
    c.pass(Y, H, controls, false);  // the downwash of Y (independent of H)
    c.implied_h();
    H = c.Hstar;
  }
  c.pass(Y, H, controls, jacobian != nullptr);
  if (jacobian) c.jacobian(*jacobian);
  return c.Rs * c.B.D.transpose();
}

}  // namespace hhc::response
