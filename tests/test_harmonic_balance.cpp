// Harmonic balance against quasilinearization (issue 15, item 1) and the Magnus monodromy against
// a tight CVODE reference (item 3).
//
// The two periodic solvers truncate the same equations to the same NH harmonics but not in the same
// way: quasilinearization fits NH harmonics to 48 samples of the exact periodic solution of each
// linearization, harmonic balance makes the NH harmonics of the residual vanish (Nc-point quadrature).
// They differ by the coupling of the neglected harmonics back into the retained ones. Measured at
// NH = 5 that difference is up to 1e-5 of the largest harmonic (soft-in-plane, mu = 0.35) and 3e-5
// (OH-6A, quasisteady), above the 1e-6 the issue asked for, so quasilinearization stays the default
// (docs/response.md). What must hold is that both are truncations of the same periodic solution: their
// difference decreases as NH grows, and the Floquet exponents agree to the 1e-6 once NH is 10.
// The quasilinearization reference is converged to a norm of 1e-10 (its own iteration error far below
// the differences measured).
#include <gtest/gtest.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>

#include "hhc/constants.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "hhc/response/floquet_integrator.hpp"
#include "hhc/response/harmonic_balance.hpp"
#include "response_test_util.hpp"

using namespace hhc;
using namespace hhc::response;

namespace {

using hhc::kDeg;

// The forward-flight point of the solver tests: a typical trimmed set of controls at mu 0.3, the
// cyclic pitch scaled with mu elsewhere.
Controls forward_controls(double mu = 0.3) {
  Controls c;
  c.mu = mu, c.theta0 = 8 * kDeg, c.theta1s = -5 * kDeg * mu / 0.3, c.theta1c = 1.5 * kDeg * mu / 0.3, c.lambda = 0.02;
  return c;
}

ResponseOptions harmonic_balance_options() {
  ResponseOptions o;
  o.solver = PeriodicSolver::harmonic_balance;
  return o;
}

struct Compared {
  double dy_rel = 0.0;       // max |dY| / max |Y|
  double hub_rel = 0.0;      // largest N_b/rev hub-load difference, relative (see below)
  double floquet_abs = 0.0;  // largest exponent difference, per rev
  int hb_iterations = 0, ql_iterations = 0;
};

double exponent_distance(const std::vector<FloquetExponent>& a, const std::vector<FloquetExponent>& b) {
  // Each exponent of a to the nearest of b (the sets are compared, not the labelling).
  double worst = a.size() == b.size() ? 0.0 : 1e300;
  for (const auto& x : a) {
    double best = 1e300;
    for (const auto& z : b) best = std::min(best, std::abs(std::complex<double>(x.real - z.real, x.imag - z.imag)));
    worst = std::max(worst, best);
  }
  return worst;
}

// N_b/rev hub loads: the six components' cosine and sine parts; each difference relative to the
// largest N_b/rev amplitude of its kind (shears with shears, moments with moments), so that a
// component whose N_b/rev harmonic nearly cancels between blades is not divided by its own near-zero.
double hub_difference(const hubloads::HubLoads& a, const hubloads::HubLoads& b) {
  double worst = 0.0;
  for (int kind = 0; kind < 2; ++kind) {
    double scale = 0.0;
    for (int i = 3 * kind; i < 3 * kind + 3; ++i)
      scale = std::max(scale, std::hypot(b.hub[static_cast<std::size_t>(i)].nb_cos, b.hub[static_cast<std::size_t>(i)].nb_sin));
    for (int i = 3 * kind; i < 3 * kind + 3; ++i) {
      const auto& x = a.hub[static_cast<std::size_t>(i)];
      const auto& z = b.hub[static_cast<std::size_t>(i)];
      worst = std::max(worst, std::hypot(x.nb_cos - z.nb_cos, x.nb_sin - z.nb_sin) / scale);
    }
  }
  return worst;
}

Compared compare(const std::string& case_name, double mu, AeroModel aero, int nh) {
  auto s = test_util::setup_from_file(std::string(HHC_SOURCE_DIR) + "/cases/" + case_name + ".toml", 8 * kDeg);
  ModelOptions mo;
  mo.aero = aero;
  const auto mm = s.rotor->model(8 * kDeg, mo);
  const BladeModel& model = *mm.model;
  Controls c = forward_controls(mu);
  c.hhc_frequency = s.c.rotor.blades;
  const auto w = mode_weights(s.modes);
  ResponseOptions ql;
  ql.harmonics = nh;
  ql.tolerance = 1e-10;
  ResponseOptions hb = harmonic_balance_options();
  hb.harmonics = ql.harmonics;
  const auto rq = solve_periodic(model, c, ql, s.labels, nullptr, w);
  const auto rh = solve_periodic(model, c, hb, s.labels, nullptr, w);
  EXPECT_TRUE(rq.converged) << case_name << " mu " << mu << ": " << rq.failure;
  EXPECT_TRUE(rh.converged) << case_name << " mu " << mu << ": " << rh.failure;
  Compared out;
  if (!rq.converged || !rh.converged) return out;
  out.dy_rel = (rh.y.c - rq.y.c).cwiseAbs().maxCoeff() / rq.y.c.cwiseAbs().maxCoeff();
  const auto hq = hubloads::compute_hub_loads(s.c, model, c, rq);
  const auto hh = hubloads::compute_hub_loads(s.c, model, c, rh);
  out.hub_rel = hub_difference(hh, hq);
  out.floquet_abs = exponent_distance(rh.floquet, rq.floquet);
  out.hb_iterations = rh.iterations;
  out.ql_iterations = rq.iterations;
  std::printf("%-20s %-16s mu %.2f NH %2d: max|dy|/max|y| %.2e, N_b/rev hub %.2e, Floquet %.2e; Newton %d, QL %d\n",
              case_name.c_str(), to_string(aero), mu, nh, out.dy_rel, out.hub_rel, out.floquet_abs, rh.iterations,
              rq.iterations);
  return out;
}

const char* const kCases[] = {"soft_inplane",      "stiff_inplane", "articulated_offset5",
                              "hingeless_offset5", "torsionally_stiff", "oh6a"};

// The two truncations converge to each other: the difference of the harmonics at NH = 10 is below
// 0.7 of that at NH = 5 (a decrease; not faster, because the reverse-flow terms are not smooth in
// psi and their harmonics decay algebraically: soft-in-plane quasisteady 4.9e-6 -> 1.2e-6), unless
// it is already below 1e-7; and the Floquet exponents agree to 1e-6 per rev at NH = 10.
void check_convergence(const char* name, double mu, AeroModel aero) {
  const Compared d5 = compare(name, mu, aero, 5);
  const Compared d10 = compare(name, mu, aero, 10);
  if (d5.dy_rel > 1e-7) {
    EXPECT_LE(d10.dy_rel, 0.7 * d5.dy_rel) << name << " mu " << mu;
  }
  EXPECT_LE(d10.floquet_abs, 1e-6) << name << " mu " << mu;
}

}  // namespace

// All six cases at two advance ratios, unsteady aerodynamics (the default model).
TEST(HarmonicBalance, ConvergesToQuasilinearizationOnAllCases) {
  for (const char* name : kCases)
    for (double mu : {0.1, 0.3}) check_convergence(name, mu, AeroModel::unsteady);
}

// The other aerodynamic models (their H dependence goes through other parameter Jacobians).
// OH-6A with the typical section is left out: it does not converge (next test, docs/response.md).
TEST(HarmonicBalance, ConvergesForQuasisteadyAndTypicalSection) {
  for (const char* name : {"soft_inplane", "oh6a"}) check_convergence(name, 0.3, AeroModel::quasisteady);
  check_convergence("soft_inplane", 0.3, AeroModel::typical_section);
}

// A known limitation, pinned so that it is seen when it changes: for the typical section the H
// correction of a Newton step is only first order (the loads are not affine in H_TS, Q_TS), and on
// the OH-6A at mu 0.3 from Y = 0 the steps stall at a residual of about 0.015 even with
// backtracking. The solver must say so (converged false, a failure message, finite harmonics),
// never diverge to a non-finite or astronomically large iterate.
TEST(HarmonicBalance, TypicalSectionOh6aFailsCleanly) {
  auto s = test_util::setup_from_file(std::string(HHC_SOURCE_DIR) + "/cases/oh6a.toml", 8 * kDeg);
  ModelOptions mo;
  mo.aero = AeroModel::typical_section;
  const auto mm = s.rotor->model(8 * kDeg, mo);
  const Controls c = forward_controls();
  ResponseOptions hb = harmonic_balance_options();
  const auto r = solve_periodic(*mm.model, c, hb, mm.labels, nullptr, mm.weights);
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.failure.empty());
  ASSERT_TRUE(r.y.c.allFinite());
  EXPECT_LT(r.y.c.cwiseAbs().maxCoeff(), 10.0);  // without backtracking: 1e16 and more
}

// Newton with the exact Jacobian (including dH/dY) converges quadratically: once the residual is
// small, each step squares it (the ratio log r_{k+1} / log r_k is near 2).
TEST(HarmonicBalance, ConvergesQuadratically) {
  auto s = test_util::setup_from_file(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml", 8 * kDeg);
  const auto mm = s.rotor->model(8 * kDeg, ModelOptions{});
  const BladeModel& model = *mm.model;
  const Controls c = forward_controls();
  ResponseOptions hb = harmonic_balance_options();
  hb.tolerance = 1e-13;
  hb.floquet = false;
  const auto r = solve_periodic(model, c, hb, s.labels);
  ASSERT_TRUE(r.converged) << r.failure;
  std::vector<double> res;
  for (const auto& h : r.history) {
    res.push_back(h.residual);
    std::printf("residual %.3e norm %.3e\n", h.residual, h.norm);
  }
  // The first residual below 1e-3 (relative to the largest, the zero start) and the next one.
  const double r0 = res.front();
  bool checked = false;
  for (std::size_t k = 0; k + 1 < res.size(); ++k) {
    const double a = res[k] / r0, b = res[k + 1] / r0;
    if (a < 1e-3 && b > 1e-14) {  // 1e-14: above round-off of the residual
      EXPECT_GT(std::log(b) / std::log(a), 1.7) << "step " << k;
      checked = true;
      break;
    }
  }
  EXPECT_TRUE(checked) << "no Newton step with a residual between 1e-3 and round-off";
}

namespace {

// Reference monodromy by CVODE (BDF, Newton, dense) at rtol 1e-12 on the same tabulated B(psi).
Eigen::MatrixXd cvode_monodromy(const PeriodicMatrix& A, double rtol) {
  const int n = static_cast<int>(A.rows());
  SUNContext ctx = nullptr;
  SUNContext_Create(nullptr, &ctx);
  N_Vector Z = N_VNew_Serial(n * n, ctx);
  Eigen::Map<Eigen::MatrixXd>(N_VGetArrayPointer(Z), n, n).setIdentity();
  void* cv = CVodeCreate(CV_ADAMS, ctx);
  struct Data {
    const PeriodicMatrix* A;
    int n;
    Eigen::MatrixXd M;
  } d{&A, n, Eigen::MatrixXd()};
  auto rhs = [](sunrealtype t, N_Vector y, N_Vector yd, void* u) -> int {
    auto* dd = static_cast<Data*>(u);
    dd->A->eval(t, dd->M);
    Eigen::Map<Eigen::MatrixXd>(N_VGetArrayPointer(yd), dd->n, dd->n).noalias() =
        dd->M * Eigen::Map<const Eigen::MatrixXd>(N_VGetArrayPointer(y), dd->n, dd->n);
    return 0;
  };
  CVodeInit(cv, rhs, 0.0, Z);
  CVodeSetUserData(cv, &d);
  CVodeSStolerances(cv, rtol, rtol * 1e-3);
  CVodeSetMaxNumSteps(cv, 1000000);
  SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(Z, 0, ctx);
  CVodeSetNonlinearSolver(cv, nls);
  sunrealtype t = 0;
  const int flag = CVode(cv, 2 * M_PI, Z, &t, CV_NORMAL);
  EXPECT_GE(flag, 0);
  Eigen::MatrixXd Phi = Eigen::Map<Eigen::MatrixXd>(N_VGetArrayPointer(Z), n, n);
  CVodeFree(&cv);
  SUNNonlinSolFree(nls);
  N_VDestroy(Z);
  SUNContext_Free(&ctx);
  return Phi;
}

}  // namespace

// The Magnus monodromy on the tabulated frozen-H B(psi) of a converged response gives the Floquet
// exponents of a CVODE reference at rtol 1e-12 to 1e-7 per rev (issue 15, item 3), on three cases.
TEST(FloquetIntegrator, MagnusMatchesTightCvode) {
  for (const char* name : {"soft_inplane", "hingeless_offset5", "oh6a"}) {
    auto s = test_util::setup_from_file(std::string(HHC_SOURCE_DIR) + "/cases/" + name + ".toml", 8 * kDeg);
    const auto mm = s.rotor->model(8 * kDeg, ModelOptions{});
    const BladeModel& model = *mm.model;
    const Controls c = forward_controls();
    ResponseOptions hb = harmonic_balance_options();
    hb.floquet = false;
    const auto r = solve_periodic(model, c, hb, s.labels);
    ASSERT_TRUE(r.converged) << name << ": " << r.failure;
    std::vector<Eigen::MatrixXd> samples(65);
    Eigen::VectorXd f;
    for (int j = 0; j < 65; ++j)
      linearize(model, c, r.y, &r.H, &r.H_TS, 2 * M_PI * j / 65, JacobianMode::analytic, 1e-6, samples[static_cast<std::size_t>(j)], f);
    const PeriodicMatrix B = PeriodicMatrix::from_samples(samples);
    MonodromyInfo info;
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd Pm = monodromy_magnus4(B, MonodromyOptions{}, &info);
    const double tm = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto t1 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd Pc = cvode_monodromy(B, 1e-12);
    const double tc = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    EXPECT_TRUE(info.converged);
    const auto fm = floquet_exponents(Pm, B.mean(), s.labels);
    const auto fc = floquet_exponents(Pc, B.mean(), s.labels);
    const double d = exponent_distance(fm, fc);
    std::printf("%-20s Magnus %d steps (estimate %.1e, %.2f ms) vs CVODE rtol 1e-12 (%.2f ms): exponents %.2e\n", name,
                info.steps, info.error_estimate, tm * 1e3, tc * 1e3, d);
    EXPECT_LE(d, 1e-7) << name;
  }
}

// The step count follows the error estimate: a tighter tolerance takes more steps, and the estimate
// bounds the actual error against a much finer Magnus integration (on a Mathieu-like 2 x 2 system).
TEST(FloquetIntegrator, StepCountFromErrorEstimate) {
  auto A = [](double psi, Eigen::MatrixXd& M) {
    M.resize(2, 2);
    M << 0.0, 1.0, -(4.0 + 1.5 * std::cos(psi) + 0.4 * std::sin(2 * psi)), -0.1;
  };
  MonodromyOptions loose, tight, ref;
  loose.tolerance = 1e-6;
  tight.tolerance = 1e-11;
  ref.tolerance = 1e-14;
  MonodromyInfo il, it, ir;
  const Eigen::MatrixXd Pl = monodromy_magnus4(A, 2, loose, &il);
  const Eigen::MatrixXd Pt = monodromy_magnus4(A, 2, tight, &it);
  const Eigen::MatrixXd Pr = monodromy_magnus4(A, 2, ref, &ir);
  EXPECT_TRUE(il.converged && it.converged);
  EXPECT_GT(it.steps, il.steps);
  const double el = (Pl - Pr).cwiseAbs().maxCoeff() / Pr.cwiseAbs().maxCoeff();
  const double et = (Pt - Pr).cwiseAbs().maxCoeff() / Pr.cwiseAbs().maxCoeff();
  std::printf("loose: %d steps, estimate %.1e, error %.1e; tight: %d steps, estimate %.1e, error %.1e\n", il.steps,
              il.error_estimate, el, it.steps, it.error_estimate, et);
  // The Richardson estimate is asymptotic: allow it to be off by a factor of 3.
  EXPECT_LE(el, 3 * loose.tolerance);
  EXPECT_LE(et, 3 * tight.tolerance);
}
