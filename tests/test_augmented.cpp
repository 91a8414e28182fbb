// The full linearization (issue 16): the augmented states of every station in the perturbation
// state (runtime/src/response/augmented.cpp). Checks: the kernels' H column and Q row against
// central differences of the same kernels; the structured product equals the dense matrix; the
// hover eigenvalues of a flap-lag-torsion blade solve the frequency-domain characteristic equation
// assembled independently (the transfer function H/Q of 4.21-4.22 at complex s); the labels; the
// sanity bar of the issue; Floquet at mu -> 0 equals hover with the augmented states.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <set>

#include "hhc/constants.hpp"
#include "hhc/parallel.hpp"
#include "hhc/response/augmented.hpp"
#include "hhc/response/hover.hpp"
#include "hhc/response/periodic.hpp"
#include "response_test_util.hpp"

using namespace hhc;
using namespace hhc::response;

namespace {
const std::string kSoft = std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml";

struct SoftHover {
  test_util::Setup s;
  Controls c;
  SoftHover() : s(test_util::setup_from_file(kSoft, 8 * kDeg)) {
    c.theta0 = 8 * kDeg;
    c.lambda = 0.05;
  }
};
// The largest distance in the complex plane from an exponent of `ref` to the nearest one of `got`.
double worst_nearest(const std::vector<AugmentedExponent>& ref, const std::vector<AugmentedExponent>& got) {
  double worst = 0.0;
  for (const auto& e : ref) {
    double best = 1e9;
    for (const auto& g : got) best = std::min(best, std::hypot(g.real - e.real, g.imag - e.imag));
    worst = std::max(worst, best);
  }
  return worst;
}
}  // namespace

// R_H and Q_y, Q_y*, Q_y** (ParameterJacobians) against central differences of the same kernels
// at a loaded, non-symmetric state (forward flight, nonzero rates, nonzero H).
TEST(Augmented, HColumnAndQRowMatchCentralDifferences) {
  SoftHover f;
  const auto mm = f.s.rotor->model(f.c.theta0, ModelOptions{});
  const BladeModel& model = *mm.model;
  const int m = model.modes(), ns = static_cast<int>(model.stations().size());
  Controls c = f.c;
  c.mu = 0.3;
  c.theta1s = -3 * kDeg;
  Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(m, 0.02, -0.01), yd = Eigen::VectorXd::LinSpaced(m, -0.01, 0.01),
                  ydd = Eigen::VectorXd::LinSpaced(m, 0.005, -0.003);
  std::vector<double> H(static_cast<std::size_t>(ns));
  for (int s = 0; s < ns; ++s) H[static_cast<std::size_t>(s)] = 0.01 + 0.001 * s;
  const double psi = 1.1;
  Evaluation ev, ep, em;
  ParameterJacobians pj;
  model.evaluate(y, yd, ydd, psi, c, H, true, ev, 0.0, &pj);
  const double h = 1e-6;
  double eH = 0, sH = 0;
  for (int s = 0; s < ns; s += 7) {
    auto Hp = H, Hm = H;
    Hp[static_cast<std::size_t>(s)] += h;
    Hm[static_cast<std::size_t>(s)] -= h;
    model.evaluate(y, yd, ydd, psi, c, Hp, false, ep);
    model.evaluate(y, yd, ydd, psi, c, Hm, false, em);
    eH = std::max(eH, ((ep.R - em.R) / (2 * h) - pj.R_H.col(s)).cwiseAbs().maxCoeff());
    sH = std::max(sH, pj.R_H.col(s).cwiseAbs().maxCoeff());
  }
  // The loads are affine in H: central differences are exact up to round-off (~1e-16 / h).
  EXPECT_LT(eH, 1e-7 * sH);
  const Eigen::MatrixXd* rows[3] = {&pj.Q_y, &pj.Q_yd, &pj.Q_ydd};
  for (int a = 0; a < 3; ++a) {
    double e = 0, sc = 0;
    for (int j = 0; j < m; ++j) {
      Eigen::VectorXd yp = y, ypd = yd, ypdd = ydd, ym = y, ymd = yd, ymdd = ydd;
      Eigen::VectorXd* P[3] = {&yp, &ypd, &ypdd};
      Eigen::VectorXd* M[3] = {&ym, &ymd, &ymdd};
      (*P[a])(j) += h;
      (*M[a])(j) -= h;
      model.evaluate(yp, ypd, ypdd, psi, c, H, false, ep);
      model.evaluate(ym, ymd, ymdd, psi, c, H, false, em);
      for (int s = 0; s < ns; ++s) {
        const double fd = (ep.stations[static_cast<std::size_t>(s)].Q - em.stations[static_cast<std::size_t>(s)].Q) / (2 * h);
        e = std::max(e, std::fabs(fd - (*rows[a])(s, j)));
        sc = std::max(sc, std::fabs((*rows[a])(s, j)));
      }
    }
    // Central differences, h = 1e-6: truncation O(h^2 Q''') and round-off O(1e-16/h) ~ 1e-10.
    EXPECT_LT(e, 1e-7 * std::max(sc, 1.0)) << "Q row " << a;
  }
}

// augmented_apply (the structured right-hand side of the Floquet integration) equals the dense matrix.
TEST(Augmented, StructuredProductEqualsDenseMatrix) {
  SoftHover f;
  const auto mm = f.s.rotor->model(f.c.theta0, ModelOptions{});
  const BladeModel& model = *mm.model;
  const int m = model.modes(), ns = static_cast<int>(model.stations().size()), n = 2 * m + 2 * ns;
  Controls c = f.c;
  c.mu = 0.3;
  Eigen::VectorXd y = Eigen::VectorXd::Constant(m, 0.01), z = Eigen::VectorXd::Zero(m);
  std::vector<double> H(static_cast<std::size_t>(ns), 0.02);
  AugmentedBlocks b;
  augmented_blocks(model, y, z, z, 0.7, c, H, JacobianMode::analytic, 1e-6, b);
  const auto aero = station_aero(model);
  const Eigen::MatrixXd A = augmented_matrix(b, aero);
  const Eigen::MatrixXd X = Eigen::MatrixXd::Random(n, 5);
  Eigen::MatrixXd Y;
  augmented_apply(b, aero, X, Y);
  EXPECT_LT((Y - A * X).cwiseAbs().maxCoeff(), 1e-12 * (A.cwiseAbs().maxCoeff() * X.cwiseAbs().maxCoeff()));
}

// Flap-lag-torsion hover (soft-in-plane, 8 deg, lambda 0.05): every eigenvalue s of the assembled
// augmented matrix makes the frequency-domain dynamic matrix singular,
//   D(s) = R_y** s^2 + R_y* s + R_y + R_H diag(C_n(s)) (Q_y + Q_y* s + Q_y** s^2),
//   C_n(s) = (0.006825 k_n^2 + 0.10805 k_n s) / (s^2 + 0.3455 k_n s + 0.01365 k_n^2)   (H/Q of 4.21-4.22),
// a formulation that shares only the kernel Jacobians with the time-domain assembly. And the
// structural count, the labels and the sanity bar of issue 16.
TEST(Augmented, HoverEigenvaluesSolveTheCharacteristicEquation) {
  SoftHover f;
  const auto mm = f.s.rotor->model(f.c.theta0, ModelOptions{});
  const BladeModel& model = *mm.model;
  const int m = model.modes(), ns = static_cast<int>(model.stations().size());
  HoverOptions ho;
  const auto full_hover = solve_hover_full(model, f.c, ho, f.s.labels);
  const auto& r = full_hover.hover;
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(static_cast<int>(full_hover.structural.size()), 2 * m);
  ASSERT_EQ(static_cast<int>(r.eigenvalues.size()), 2 * m);
  ASSERT_EQ(static_cast<int>(full_hover.aerodynamic.size()), 2 * ns);
  // The Jacobians at the equilibrium (H = Q/2).
  Evaluation ev;
  ParameterJacobians pj;
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(m);
  model.evaluate(r.y0, z, z, 0.0, f.c, {}, true, ev, 0.5, nullptr);
  std::vector<double> H(static_cast<std::size_t>(ns));
  for (int s = 0; s < ns; ++s) H[static_cast<std::size_t>(s)] = 0.5 * ev.stations[static_cast<std::size_t>(s)].Q;
  model.evaluate(r.y0, z, z, 0.0, f.c, H, true, ev, 0.0, &pj);
  const auto aero = station_aero(model);
  auto D = [&](std::complex<double> s) {
    Eigen::MatrixXcd C = Eigen::MatrixXcd::Zero(ns, ns);
    for (int n = 0; n < ns; ++n) {
      const double k = aero[static_cast<std::size_t>(n)].k;
      C(n, n) = (0.006825 * k * k + 0.10805 * k * s) / (s * s + 0.3455 * k * s + 0.01365 * k * k);
    }
    Eigen::MatrixXcd Q = pj.Q_y.cast<std::complex<double>>() + s * pj.Q_yd.cast<std::complex<double>>() +
                         s * s * pj.Q_ydd.cast<std::complex<double>>();
    return Eigen::MatrixXcd(ev.R_ydd.cast<std::complex<double>>() * s * s + ev.R_yd.cast<std::complex<double>>() * s +
                            ev.R_y.cast<std::complex<double>>() + pj.R_H.cast<std::complex<double>>() * C * Q);
  };
  for (const auto& e : full_hover.structural) {
    const std::complex<double> s(e.real, e.imag);
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(D(s));
    const auto sv = svd.singularValues();
    // Singular to round-off of the 12 x 12 dynamic matrix (condition of the modal matrices ~1e4).
    EXPECT_LT(sv(m - 1), 1e-9 * sv(0)) << "structural eigenvalue " << s << " (" << e.dominant << ", mode " << e.mode << ")";
  }
  // Each mode carries exactly one pair (the duplicate label of issue 16 is gone).
  std::multiset<int> modes;
  for (const auto& e : full_hover.structural) modes.insert(e.mode);
  for (int k = 1; k <= m; ++k) EXPECT_EQ(modes.count(k), 2u) << "mode " << k;
  // The slowest aerodynamic exponent belongs to the innermost station (k ~ 0.14: about -0.0066/rev).
  double slowest = -1e9;
  int st = 0;
  for (const auto& e : full_hover.aerodynamic)
    if (e.real > slowest) slowest = e.real, st = e.station;
  EXPECT_EQ(st, 1);
  EXPECT_LT(slowest, 0.0);
  // Sanity bar (issue 16): first-flap damping with the full linearization within 10 % of the
  // quasisteady one (the frozen-H value is about half of it).
  ModelOptions mq;
  mq.aero = AeroModel::quasisteady;
  const auto mmq = f.s.rotor->model(f.c.theta0, mq);
  const BladeModel& mqs = *mmq.model;
  const auto q = solve_hover(mqs, f.c, ho, f.s.labels, {});
  ASSERT_TRUE(q.converged);
  auto first_flap = [](const auto& v) {
    double best = 0, imag = 1e9;
    for (const auto& e : v)
      if (e.dominant == "flap" && e.imag > 0 && e.imag < imag) imag = e.imag, best = e.real;
    return best;
  };
  const double full = first_flap(full_hover.structural), qs = first_flap(q.eigenvalues);
  EXPECT_NEAR(full / qs, 1.0, 0.10) << "full " << full << " quasisteady " << qs;
}

// Floquet with the full linearization at mu -> 0 equals the hover eigenvalues with the augmented
// states (the transition matrix of the 2m + 2ns states against the eigenvalues of the assembled
// matrix).
TEST(Augmented, FloquetHoverLimit) {
  SoftHover f;
  const auto mm = f.s.rotor->model(f.c.theta0, ModelOptions{});
  const BladeModel& model = *mm.model;
  const auto h = solve_hover_full(model, f.c, HoverOptions{}, f.s.labels);
  ASSERT_TRUE(h.hover.converged);
  ResponseOptions ro;
  ro.floquet = false;
  ro.rtol_start = 1e-9;
  ro.tolerance = 1e-11;
  // Tight as the response: the structured integrator's bound 1e-10 (default 1e-7) resolves the
  // multipliers down to ~1e-6 |Phi|, so most aerodynamic exponents are compared.
  ro.augmented_tolerance = 1e-10;
  const auto p = solve_periodic(model, f.c, ro, f.s.labels);
  ASSERT_TRUE(p.converged);
  AugmentedFloquet r;
  const double rtol = std::clamp(0.01 * p.history.back().norm, ro.rtol_min, p.history.back().rtol);
  ASSERT_TRUE(augmented_floquet(model, f.c, p.y, p.H, ro, rtol, f.s.labels, r)) << r.failure;
  ASSERT_EQ(r.structural.size(), h.structural.size());
  for (const auto& e : h.structural) {
    double best = 1e9;
    for (const auto& g : r.structural) best = std::min(best, std::hypot(g.real - e.real, g.imag - e.imag));
    // CVODE tolerance 1e-10 on the transition matrix over one period.
    EXPECT_LT(best, 1e-6) << "eigenvalue " << e.real << " " << e.imag << " (" << e.dominant << ")";
  }
  int resolved = 0;
  for (const auto& g : r.aerodynamic) {
    if (!g.resolved) continue;
    ++resolved;
    double best = 1e9;
    for (const auto& e : h.aerodynamic) best = std::min(best, std::hypot(g.real - e.real, g.imag - e.imag));
    EXPECT_LT(best, 1e-5) << "aerodynamic exponent " << g.real << " station " << g.station;
  }
  EXPECT_GT(resolved, 40);
}

// The structured integrators of the full linearization's transition matrix (Lawson RK4, `structured`,
// and Lawson-DOP853, `lawson8`, with the constant blocks exact, error-controlled at augmented_tolerance
// 1e-7) against CVODE Adams at relative tolerance 1e-11 (the reference, ~1e-10 on the transition matrix
// over one period), in forward flight: issue 15 item 3 asks 1e-7 per rev on the exponents. Structural
// exponents are matched to the nearest reference exponent in the complex plane; resolved aerodynamic
// exponents too (those with |multiplier| well above both integrations' resolution).
TEST(Augmented, StructuredFloquetMatchesTightCvode) {
  for (const auto& [file, mu] : {std::pair<std::string, double>{kSoft, 0.3},
                                 {std::string(HHC_SOURCE_DIR) + "/cases/hingeless_offset5.toml", 0.3}}) {
    SCOPED_TRACE(file + " mu " + std::to_string(mu));
    const test_util::Setup s = test_util::setup_from_file(file, 8 * kDeg);
    Controls c;
    c.mu = mu, c.theta0 = 8 * kDeg, c.theta1s = -4 * kDeg, c.theta1c = 1 * kDeg, c.lambda = 0.02;
    const auto mm = s.rotor->model(c.theta0, ModelOptions{});
    const BladeModel& model = *mm.model;
    ResponseOptions ro;
    ro.floquet = false;
    const auto p = solve_periodic(model, c, ro, s.labels);
    ASSERT_TRUE(p.converged);
    AugmentedFloquet ref;
    ResponseOptions rc = ro;
    rc.augmented_integrator = ResponseOptions::AugmentedIntegrator::cvode;
    rc.rtol_min = 1e-11;
    ASSERT_TRUE(augmented_floquet(model, c, p.y, p.H, rc, 1e-11, s.labels, ref)) << ref.failure;
    for (const auto integ : {ResponseOptions::AugmentedIntegrator::structured, ResponseOptions::AugmentedIntegrator::lawson8}) {
      const char* name = integ == ResponseOptions::AugmentedIntegrator::lawson8 ? "lawson8" : "structured";
      SCOPED_TRACE(name);
      ResponseOptions ri = ro;
      ri.augmented_integrator = integ;
      AugmentedFloquet fast;
      ASSERT_TRUE(augmented_floquet(model, c, p.y, p.H, ri, next_rtol(p, ri), s.labels, fast)) << fast.failure;
      EXPECT_LE(fast.error_estimate, ri.augmented_tolerance);
      ASSERT_EQ(fast.structural.size(), ref.structural.size());
      const double worst = worst_nearest(ref.structural, fast.structural);
      EXPECT_LT(worst, 1e-7) << "structural exponents, " << name << " vs CVODE";
      int compared = 0;
      double worst_aero = 0.0;
      for (const auto& g : fast.aerodynamic) {
        if (!g.resolved || g.multiplier_abs < 1e-2) continue;
        ++compared;
        double best = 1e9;
        for (const auto& e : ref.aerodynamic) best = std::min(best, std::hypot(g.real - e.real, g.imag - e.imag));
        worst_aero = std::max(worst_aero, best);
        EXPECT_LT(best, 1e-6) << "aerodynamic exponent " << g.real << " station " << g.station;
      }
      EXPECT_GT(compared, 10);
      std::cout << "  " << name << " vs CVODE 1e-11: structural " << worst << ", aerodynamic (" << compared << ") "
                << worst_aero << " per rev; " << fast.steps << " steps, estimate " << fast.error_estimate << ", "
                << fast.rhs_evaluations << " products N X\n";
    }
  }
}

// Lawson-DOP853 (`lawson8`) against Lawson RK4 (`structured`) on the six cases at mu 0.1-0.4
// (unsteady, harmonic-balance response): both meet their bound, the structural exponents agree to
// 1e-7 per rev; the step count follows the estimate (soft-in-plane at mu 0.3: a bound 100 times
// tighter takes more steps and meets it). Prints steps, products N X and times (not asserted).
// Given controls of the six-case comparisons: theta0 8 deg, lambda 0.02, the cyclic scaled with mu.
static Controls given_controls(double mu) {
  Controls c;
  c.mu = mu, c.theta0 = 8 * kDeg, c.theta1s = -4 * kDeg * mu / 0.3, c.theta1c = 1 * kDeg * mu / 0.3, c.lambda = 0.02;
  return c;
}

// fn(name, mu, model, controls, harmonic-balance response without Floquet, its options, labels) on the
// six cases at mu 0.1-0.4 (unsteady, the given controls above); a point without a periodic response
// is reported and skipped.
template <class Fn>
void on_six_cases(Fn fn) {
  for (const char* name : {"soft_inplane", "stiff_inplane", "hingeless_offset5", "articulated_offset5", "torsionally_stiff", "oh6a"}) {
    const test_util::Setup s = test_util::setup_from_file(std::string(HHC_SOURCE_DIR) + "/cases/" + name + ".toml", 8 * kDeg);
    for (double mu : {0.1, 0.2, 0.3, 0.4}) {
      SCOPED_TRACE(std::string(name) + " mu " + std::to_string(mu));
      const Controls c = given_controls(mu);
      const auto mm = s.rotor->model(c.theta0, ModelOptions{});
      ResponseOptions ro;
      ro.floquet = false;
      ro.solver = PeriodicSolver::harmonic_balance;
      const auto p = solve_periodic(*mm.model, c, ro, s.labels);
      if (!p.converged) {
        std::cout << "  " << name << " mu " << mu << ": no periodic response (" << p.failure << "), skipped\n";
        continue;
      }
      fn(name, mu, *mm.model, c, p, ro, s.labels);
    }
  }
}

TEST(Augmented, Lawson8MatchesLawson4OnTheSixCases) {
  int compared = 0;
  on_six_cases([&](const char* name, double mu, const BladeModel& model, const Controls& c, const ResponseResult& p,
                   const ResponseOptions& ro, const std::vector<std::string>& labels) {
    ResponseOptions r4 = ro, r8 = ro;
    r4.augmented_integrator = ResponseOptions::AugmentedIntegrator::structured;
    r8.augmented_integrator = ResponseOptions::AugmentedIntegrator::lawson8;
    AugmentedFloquet f4, f8;
    const bool ok4 = augmented_floquet(model, c, p.y, p.H, r4, next_rtol(p, r4), labels, f4);
    const bool ok8 = augmented_floquet(model, c, p.y, p.H, r8, next_rtol(p, r8), labels, f8);
    EXPECT_EQ(ok4, ok8) << f4.failure << " / " << f8.failure;
    if (!ok4 || !ok8) return;
    ++compared;
    EXPECT_LE(f8.error_estimate, r8.augmented_tolerance);
    ASSERT_EQ(f4.structural.size(), f8.structural.size());
    const double d = worst_nearest(f4.structural, f8.structural);
    EXPECT_LT(d, 1e-7);
    std::printf("  %-20s mu %.1f: RK4 %4d steps %5ld N X est %.1e %6.1f ms | DOP853 %3d steps %5ld N X est %.1e %6.1f ms | structural %.1e\n",
                name, mu, f4.steps, f4.rhs_evaluations, f4.error_estimate, 1e3 * f4.time_s, f8.steps, f8.rhs_evaluations,
                f8.error_estimate, 1e3 * f8.time_s, d);
    if (std::string(name) == "soft_inplane" && mu == 0.3) {
      ResponseOptions rt = r8;
      rt.augmented_tolerance = 1e-9;
      AugmentedFloquet ft;
      ASSERT_TRUE(augmented_floquet(model, c, p.y, p.H, rt, next_rtol(p, rt), labels, ft)) << ft.failure;
      EXPECT_GT(ft.steps, f8.steps);
      EXPECT_LE(ft.error_estimate, rt.augmented_tolerance);
      EXPECT_LT(worst_nearest(ft.structural, f8.structural), 1e-7);
      std::printf("  soft_inplane mu 0.3, bound 1e-9: DOP853 %d steps, estimate %.1e\n", ft.steps, ft.error_estimate);
    }
  });
  EXPECT_GE(compared, 20);
}

// The sketched coarse pass of Lawson-DOP853 (ResponseOptions::augmented_sketch = 8, the default: the
// coarse pass of each pair integrates 8 random-sign columns, and the fine pass is returned) against
// the whole coarse pass (augmented_sketch = 0, the extrapolated pair) on the six cases at mu 0.1-0.4:
// against a tight reference (the whole pair at a bound of 1e-11), the estimate bounds the actual error
// of the matrix returned, and it meets the bound; the structural exponents of the two agree to
// 1e-7 per rev. Prints both estimates, the step counts and the errors (docs/response.md section 5).
TEST(Augmented, SketchedEstimateBoundsTheErrorOnTheSixCases) {
  int compared = 0;
  double lo = 1e300, hi = 0.0;
  on_six_cases([&](const char* name, double mu, const BladeModel& model, const Controls& c, const ResponseResult& p,
                   const ResponseOptions& ro, const std::vector<std::string>& labels) {
    ResponseOptions rs = ro, rf = ro, rt = ro;
    rs.augmented_sketch = 8;
    rf.augmented_sketch = 0;
    rt.augmented_sketch = 0, rt.augmented_tolerance = 1e-11;
    AugmentedFloquet fs, ff, ft;
    ASSERT_TRUE(augmented_floquet(model, c, p.y, p.H, rs, next_rtol(p, rs), labels, fs)) << fs.failure;
    ASSERT_TRUE(augmented_floquet(model, c, p.y, p.H, rf, next_rtol(p, rf), labels, ff)) << ff.failure;
    ASSERT_TRUE(augmented_floquet(model, c, p.y, p.H, rt, next_rtol(p, rt), labels, ft)) << ft.failure;
    ++compared;
    const double scale = ft.transition.cwiseAbs().maxCoeff();
    const double err_s = (fs.transition - ft.transition).cwiseAbs().maxCoeff() / scale;
    const double err_f = (ff.transition - ft.transition).cwiseAbs().maxCoeff() / scale;
    EXPECT_LE(fs.error_estimate, rs.augmented_tolerance);
    EXPECT_LE(err_s, fs.error_estimate);
    EXPECT_LE(err_s, rs.augmented_tolerance);
    const double d = worst_nearest(ff.structural, fs.structural);
    EXPECT_LT(d, 1e-7);
    lo = std::min(lo, fs.error_estimate / err_s), hi = std::max(hi, fs.error_estimate / err_s);
    std::printf("  %-20s mu %.1f: sketch %3d steps est %.1e err %.1e | whole %3d steps est %.1e err %.1e | tight %3d | structural %.1e\n",
                name, mu, fs.steps, fs.error_estimate, err_s, ff.steps, ff.error_estimate, err_f, ft.steps, d);
  });
  std::printf("  sketched estimate / actual error: %.1f to %.1f\n", lo, hi);
  EXPECT_GE(compared, 20);
}

// The typical-section model with its states (issue 16 item 1): the augmented matrix of
// augmented_blocks (one aerodynamic station, the typical one; Q_TS = the typical station's downwash
// folded into the loads' Jacobians) against central differences of the nonlinear first-order
// system assembled here from the kernels' residual and downwash only:
//   z = [y, y*, X1, X2],  H_TS = h1 X1 + h2 X2 + H0,  Q_TS = Q_ts(y, y*, y**),
//   y** from R(y, y*, y**; H_TS, Q_TS(y, y*, y**)) = 0 (Newton),  X* = [X2; A21 X1 + A22 X2 + Q_TS].
TEST(Augmented, TypicalSectionMatrixMatchesTheNonlinearSystem) {
  SoftHover f;
  ModelOptions mo;
  mo.aero = AeroModel::typical_section;
  const auto mm = f.s.rotor->model(f.c.theta0, mo);
  const BladeModel& model = *mm.model;
  const int m = model.modes(), ts = model.typical_station();
  const auto aero = station_aero(model);
  ASSERT_EQ(aero.size(), 1u);
  ASSERT_EQ(aero[0].station, ts);
  Controls c = f.c;
  c.mu = 0.3;
  c.theta1s = -3 * kDeg;
  const double psi = 1.1, H0 = 0.004;
  const StationAero& a = aero[0];
  // Q_TS of a kinematic state (the downwash does not depend on H_TS, Q_TS).
  auto q_ts = [&](const Eigen::VectorXd& y, const Eigen::VectorXd& yd, const Eigen::VectorXd& ydd) {
    Evaluation e;
    model.evaluate(y, yd, ydd, psi, c, {0.0, 1.0}, false, e);
    return e.stations[static_cast<std::size_t>(ts)].Q;
  };
  // The state derivative; ydd_out: the accelerations found.
  auto rhs = [&](const Eigen::VectorXd& z, Eigen::VectorXd* ydd_out) {
    const Eigen::VectorXd y = z.head(m), yd = z.segment(m, m);
    const double X1 = z(2 * m), X2 = z(2 * m + 1), Hts = a.h1 * X1 + a.h2 * X2 + H0;
    Eigen::VectorXd ydd = Eigen::VectorXd::Zero(m);
    for (int it = 0; it < 30; ++it) {
      const double q = q_ts(y, yd, ydd);
      Evaluation e;
      ParameterJacobians pj;
      model.evaluate(y, yd, ydd, psi, c, {Hts, q}, true, e, 0.0, &pj);
      const Eigen::MatrixXd J = e.R_ydd + pj.R_TS.col(1) * pj.Q_ydd.row(ts);
      const Eigen::VectorXd step = J.partialPivLu().solve(e.R);
      ydd -= step;
      if (step.norm() < 1e-14 * std::max(1.0, ydd.norm())) break;
    }
    const double q = q_ts(y, yd, ydd);
    Eigen::VectorXd d(2 * m + 2);
    d << yd, ydd, X2, a.a21 * X1 + a.a22 * X2 + q;
    if (ydd_out) *ydd_out = ydd;
    return d;
  };
  Eigen::VectorXd z(2 * m + 2);
  z << Eigen::VectorXd::LinSpaced(m, 0.02, -0.01), Eigen::VectorXd::LinSpaced(m, -0.01, 0.01), 0.03, -0.02;
  Eigen::VectorXd ydd0;
  rhs(z, &ydd0);
  const double Hts0 = a.h1 * z(2 * m) + a.h2 * z(2 * m + 1) + H0;
  AugmentedBlocks b;
  augmented_blocks(model, z.head(m), z.segment(m, m), ydd0, psi, c,
                   {Hts0, q_ts(z.head(m), z.segment(m, m), ydd0)}, JacobianMode::analytic, 1e-6, b);
  const Eigen::MatrixXd A = augmented_matrix(b, aero);
  ASSERT_EQ(A.rows(), 2 * m + 2);
  Eigen::MatrixXd F(2 * m + 2, 2 * m + 2);
  const double h = 1e-6;
  for (int j = 0; j < 2 * m + 2; ++j) {
    Eigen::VectorXd zp = z, zm = z;
    zp(j) += h;
    zm(j) -= h;
    F.col(j) = (rhs(zp, nullptr) - rhs(zm, nullptr)) / (2 * h);
  }
  const double err = (A - F).cwiseAbs().maxCoeff(), scale = A.cwiseAbs().maxCoeff();
  std::cout << "  typical section: |A - central differences| " << err << " of " << scale << "\n";
  // Central differences of a smooth system, h = 1e-6: ~1e-10 relative (observed 1.1e-8 of 92).
  EXPECT_LT(err, 1e-6 * scale);
  // The negative control: without the Q_TS dependence the matrix is measurably different.
  Evaluation e;
  ParameterJacobians pj;
  model.evaluate(z.head(m), z.segment(m, m), ydd0, psi, c, {Hts0, q_ts(z.head(m), z.segment(m, m), ydd0)}, true, e, 0.0, &pj);
  // (The downwash depends on y and y*, not on y**: the fold is R_TS,Q [Q_y,ts Q_y*,ts].)
  const double fold = std::max((pj.R_TS.col(1) * pj.Q_y.row(ts)).cwiseAbs().maxCoeff(),
                               (pj.R_TS.col(1) * pj.Q_yd.row(ts)).cwiseAbs().maxCoeff());
  std::cout << "  typical section: largest entry of the Q_TS fold R_TS,Q Q_row " << fold << "\n";
  EXPECT_GT(fold, 1e3 * err);
}

// The typical section's full Floquet analysis: structured integrator against tight CVODE, two
// aerodynamic exponents at the typical station, and the first flap mode between frozen and the
// quasisteady value as for the unsteady model (the typical station's own lift deficiency).
TEST(Augmented, TypicalSectionFloquet) {
  const test_util::Setup s = test_util::setup_from_file(kSoft, 8 * kDeg);
  Controls c;
  c.mu = 0.3, c.theta0 = 8 * kDeg, c.theta1s = -4 * kDeg, c.theta1c = 1 * kDeg, c.lambda = 0.02;
  ModelOptions mo;
  mo.aero = AeroModel::typical_section;
  const auto mm = s.rotor->model(c.theta0, mo);
  const BladeModel& model = *mm.model;
  ResponseOptions ro;
  const auto frozen = solve_periodic(model, c, ro, s.labels);
  ASSERT_TRUE(frozen.converged) << frozen.failure;
  ResponseResult full = frozen;
  AugmentedFloquet fast, ref;
  ASSERT_TRUE(full_floquet(model, c, ro, s.labels, full, fast)) << fast.failure;
  ASSERT_EQ(fast.aerodynamic.size(), 2u);
  for (const auto& e : fast.aerodynamic) EXPECT_EQ(e.station, model.typical_station() + 1);
  ResponseOptions rc = ro;
  rc.augmented_integrator = ResponseOptions::AugmentedIntegrator::cvode;
  rc.rtol_min = 1e-11;
  ASSERT_TRUE(augmented_floquet(model, c, frozen.y, frozen.H_TS, rc, 1e-11, s.labels, ref)) << ref.failure;
  ASSERT_EQ(fast.structural.size(), ref.structural.size());
  const double worst = worst_nearest(ref.structural, fast.structural);
  EXPECT_LT(worst, 1e-7);
  // Same branches in both linearizations, and the structural exponents differ (the states matter).
  double moved = 0.0;
  ASSERT_EQ(full.floquet.size(), frozen.floquet.size());
  for (const auto& e : full.floquet) {
    const auto it = std::find_if(frozen.floquet.begin(), frozen.floquet.end(),
                                 [&](const FloquetExponent& g) { return g.branch == e.branch && (g.imag >= 0) == (e.imag >= 0); });
    ASSERT_NE(it, frozen.floquet.end()) << e.branch;
    moved = std::max(moved, std::fabs(it->real - e.real));
  }
  EXPECT_GT(moved, 1e-3);
  std::cout << "  typical section full: structured vs CVODE " << worst << " per rev; largest shift from frozen " << moved
            << "; aerodynamic " << fast.aerodynamic[0].real << ", " << fast.aerodynamic[1].real << "\n";
}

// ResponseOptions::threads: the Lawson-DOP853 passes integrate column blocks of the transition matrix
// on several threads (floquet_integrator.hpp). Each column's arithmetic is the same in any block, so
// the transition matrix, the step counts and the exponents are bitwise those of one thread. Checked
// where the pair is accepted at once (soft-in-plane mu 0.3) and where the step-count rule retries
// (the case and mu with the most steps among these), and for thread counts that do and do not
// divide the 92 columns into equal blocks.
TEST(Augmented, ThreadedColumnBlocksAreBitwiseTheSerialAnalysis) {
  struct Point {
    const char* name;
    double mu;
  };
  for (const Point pt : {Point{"soft_inplane", 0.3}, Point{"stiff_inplane", 0.4}, Point{"oh6a", 0.3}}) {
    SCOPED_TRACE(std::string(pt.name) + " mu " + std::to_string(pt.mu));
    const test_util::Setup s = test_util::setup_from_file(std::string(HHC_SOURCE_DIR) + "/cases/" + pt.name + ".toml", 8 * kDeg);
    const Controls c = given_controls(pt.mu);
    const auto mm = s.rotor->model(c.theta0, ModelOptions{});
    const BladeModel& model = *mm.model;
    ResponseOptions ro;
    ro.floquet = false;
    ro.solver = PeriodicSolver::harmonic_balance;
    const auto p = solve_periodic(model, c, ro, s.labels);
    ASSERT_TRUE(p.converged) << p.failure;
    AugmentedFloquet f1;
    ASSERT_TRUE(augmented_floquet(model, c, p.y, p.H, ro, next_rtol(p, ro), s.labels, f1)) << f1.failure;
    for (int threads : {2, 3, 7}) {
      SCOPED_TRACE("threads " + std::to_string(threads));
      ResponseOptions rt = ro;
      rt.threads = threads;
      AugmentedFloquet ft;
      const long workers_before = worker_ranges_run();
      ASSERT_TRUE(augmented_floquet(model, c, p.y, p.H, rt, next_rtol(p, rt), s.labels, ft)) << ft.failure;
      EXPECT_EQ(f1.column_blocks, 1);
      // The threaded passes ran: 92 columns make at most 3 blocks of >= 24 columns (lawson8_column_blocks).
      EXPECT_EQ(ft.column_blocks, std::min(threads, 3));
      const long workers = worker_ranges_run();
      EXPECT_GT(workers, workers_before);  // on threads of their own
      EXPECT_EQ(ft.steps, f1.steps);
      EXPECT_EQ(ft.rhs_evaluations, f1.rhs_evaluations);
      EXPECT_EQ(ft.error_estimate, f1.error_estimate);
      ASSERT_EQ(ft.transition.rows(), f1.transition.rows());
      ASSERT_EQ(ft.transition.cols(), f1.transition.cols());
      long differ = 0;
      for (Eigen::Index i = 0; i < f1.transition.size(); ++i)
        if (std::memcmp(ft.transition.data() + i, f1.transition.data() + i, sizeof(double)) != 0) ++differ;
      EXPECT_EQ(differ, 0) << "entries of the transition matrix that differ in their bits";
      EXPECT_EQ(ft.model_evaluations, f1.model_evaluations);
      // The exponents and their labels (the eigen-analyses and labellings run concurrently too).
      ASSERT_EQ(ft.structural.size(), f1.structural.size());
      for (std::size_t k = 0; k < f1.structural.size(); ++k) {
        EXPECT_EQ(std::memcmp(&ft.structural[k].real, &f1.structural[k].real, sizeof(double)), 0);
        EXPECT_EQ(std::memcmp(&ft.structural[k].imag, &f1.structural[k].imag, sizeof(double)), 0);
        EXPECT_EQ(ft.structural[k].participation, f1.structural[k].participation);
        EXPECT_EQ(ft.structural[k].mode, f1.structural[k].mode);
      }
      ASSERT_EQ(ft.aerodynamic.size(), f1.aerodynamic.size());
      for (std::size_t k = 0; k < f1.aerodynamic.size(); ++k) {
        EXPECT_EQ(ft.aerodynamic[k].real, f1.aerodynamic[k].real);
        EXPECT_EQ(ft.aerodynamic[k].station, f1.aerodynamic[k].station);
        EXPECT_EQ(ft.aerodynamic[k].resolved, f1.aerodynamic[k].resolved);
      }
      ASSERT_EQ(ft.averaged.size(), f1.averaged.size());
      for (std::size_t k = 0; k < f1.averaged.size(); ++k) EXPECT_EQ(ft.averaged[k].imag, f1.averaged[k].imag);
    }
    std::printf("  %-14s mu %.1f: %d steps, %ld products N X, estimate %.1e: threads 2, 3, 7 bitwise equal\n", pt.name, pt.mu,
                f1.steps, f1.rhs_evaluations, f1.error_estimate);
  }
}
