// Response and stability (issue: periodic response): augmented states, rigid-blade Floquet theory,
// hover vs forward flight, analytic vs finite-difference Jacobians, linearization consistency.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <complex>
#include <cstring>
#include <algorithm>

#include "hhc/constants.hpp"
#include "hhc/response/hover.hpp"
#include "hhc/response/periodic.hpp"
#include "hhc/response/unsteady.hpp"
#include "response_test_util.hpp"

using namespace hhc;
using namespace hhc::response;

namespace {
const std::string kSoft = std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml";
const std::string kStiff = std::string(HHC_SOURCE_DIR) + "/cases/stiff_inplane.toml";
using hhc::kDeg;
}  // namespace

// The Fourier solution of the augmented states equals the periodic solution of 4.21 integrated
// directly (RK4 over many periods until the transient has died), for the harmonic response.
TEST(ResponseUnsteady, HarmonicSolutionMatchesDirectIntegration) {
  const double k = 20.0;  // U_y0''/bR at a mid-span station
  for (int n : {1, 4, 8}) {
    const double A21 = -0.01365 * k * k, A22 = -0.3455 * k;
    double X1 = 0, X2 = 0;
    const int steps = 4000;
    const double h = 2 * M_PI / steps;
    auto f = [&](double psi, double x1, double x2, double& d1, double& d2) {
      d1 = x2;
      d2 = A21 * x1 + A22 * x2 + std::cos(n * psi);
    };
    double psi = 0;
    std::complex<double> Hn(0, 0);
    const int periods = 40;  // the slowest pole decays like exp(-0.17 k psi): gone after a few periods
    for (int p = 0; p < periods; ++p)
      for (int s = 0; s < steps; ++s) {
        double a1, a2, b1, b2, c1, c2, d1, d2;
        f(psi, X1, X2, a1, a2);
        f(psi + h / 2, X1 + h / 2 * a1, X2 + h / 2 * a2, b1, b2);
        f(psi + h / 2, X1 + h / 2 * b1, X2 + h / 2 * b2, c1, c2);
        f(psi + h, X1 + h * c1, X2 + h * c2, d1, d2);
        X1 += h / 6 * (a1 + 2 * b1 + 2 * c1 + d1);
        X2 += h / 6 * (a2 + 2 * b2 + 2 * c2 + d2);
        psi += h;
        if (p == periods - 1) {
          const double H = 0.006825 * k * k * X1 + 0.10805 * k * X2;  // Eqn 4.22
          Hn += H * std::exp(std::complex<double>(0, -n * psi)) * (2.0 / steps);
        }
      }
    // Q = cos(n psi) = Re(e^{i n psi}): H = Re(h_over_q e^{i n psi}), so the complex amplitude is h_over_q.
    const std::complex<double> expect = h_over_q(n, k);
    EXPECT_NEAR(Hn.real(), expect.real(), 1e-6) << "n = " << n;  // RK4 with 4000 steps: ~1e-10
    EXPECT_NEAR(Hn.imag(), expect.imag(), 1e-6) << "n = " << n;
  }
  EXPECT_DOUBLE_EQ(h_over_q(0, 20.0).real(), 0.5);  // Eqn 4.64: steady H = Q/2
  // High reduced frequency: H -> 0, the circulatory lift tends to U Q / 2 (Theodorsen C -> 1/2).
  EXPECT_LT(std::abs(h_over_q(400, 1.0)), 1e-3);
}

namespace {

struct FlapResult {
  double real_mean = 0.0, sum = 0.0;
  bool complex_pair = false;
};

FlapResult rigid_flap(double mu, ReverseFlow rf, double lock) {
  // One mode: the rigid flapping blade of the theory (with more modes, the elastic flap modes add an
  // aerodynamic coupling that shifts the first exponent by a few 1e-6).
  auto s = test_util::setup_from_text(test_util::rigid_flap_case(lock), 0.0, 1);
  ModelOptions mo;
  mo.aero = AeroModel::quasisteady;
  mo.apparent_mass = false;
  mo.reverse_flow = rf;
  const auto mm = s.model(mo);
  const BladeModel& model = *mm.model;
  Controls c;
  c.mu = mu;
  ResponseOptions ro;
  ro.rtol_start = 1e-10;  // trivial equilibrium: one iteration; tight integration for the exponents
  ro.rtol_min = 1e-11;
  ro.tabulate = 129;
  auto r = solve_periodic(model, c, ro, s.labels, nullptr, response::mode_weights(s.modes));
  EXPECT_TRUE(r.converged);
  FlapResult f;
  int count = 0;
  for (const auto& e : r.floquet)
    if (e.mode == 1) {
      f.sum += e.real;
      f.real_mean += e.real / 2;
      f.complex_pair = f.complex_pair || std::fabs(e.imag) > 1e-6;
      ++count;
    }
  EXPECT_EQ(count, 2);
  return f;
}

}  // namespace

// Rigid flapping blade about the trivial equilibrium (zero pitch and inflow), quasisteady without
// apparent mass: with the report's Eqn 4.29 (lift ~ U_y'' U_z'') the flap damping is
// (gamma/8)(1 + 4/3 mu sin psi), so the exponents sum to -gamma/8 and are -gamma/16 while complex.
TEST(ResponseFloquet, RigidFlapGammaOver16) {
  const double gamma = 8.0;
  for (double mu : {0.0, 0.25, 0.5}) {
    const FlapResult f = rigid_flap(mu, ReverseFlow::eqn_4_29, gamma);
    EXPECT_TRUE(f.complex_pair) << mu;
    // Tolerance: the integration tolerance (1e-10) and the Fourier table (129 azimuths).
    EXPECT_NEAR(f.real_mean, -gamma / 16, 1e-6) << "mu = " << mu;
    EXPECT_NEAR(f.sum, -gamma / 8, 2e-6) << "mu = " << mu;
  }
}

// With Eqn 4.31 (force normal to the resultant velocity) the damping is proportional to abs(U_y''):
// predicted sum of the flap exponents -(gamma/2) <int_0^1 x^2 abs(x + mu sin psi) dx>_psi, larger
// than gamma/8 once part of the disk is in reverse flow (mu > 0).
TEST(ResponseFloquet, ReverseFlowRaisesTheMeanDamping) {
  const double gamma = 8.0;
  for (double mu : {0.25, 0.5}) {
    double mean = 0.0;
    const int NP = 720, NX = 4000;
    for (int i = 0; i < NP; ++i) {
      const double psi = 2 * M_PI * (i + 0.5) / NP;
      double I = 0.0;
      for (int j = 0; j < NX; ++j) {
        const double x = (j + 0.5) / NX;
        I += x * x * std::fabs(x + mu * std::sin(psi)) / NX;
      }
      mean += I / NP;
    }
    const double predicted = -(gamma / 2) * mean;
    const FlapResult f = rigid_flap(mu, ReverseFlow::eqn_4_31, gamma);
    // Tolerance: midpoint quadrature of the kink of abs() (~1e-6) plus the integration tolerance.
    EXPECT_NEAR(f.sum, predicted, 2e-5) << "mu = " << mu;
    EXPECT_LT(f.sum, -gamma / 8);
  }
}

// Floquet exponents at mu -> 0 equal the hover eigenvalues at the same controls (both frozen-H).
TEST(ResponseFloquet, HoverLimit) {
  for (const auto& file : {kSoft, kStiff}) {
    const double th0 = 8 * kDeg;
    auto s = test_util::setup_from_file(file, th0);
    for (AeroModel a : {AeroModel::quasisteady, AeroModel::unsteady}) {
      ModelOptions mo;
      mo.aero = a;
      const auto mm = s.model(mo);
      const BladeModel& model = *mm.model;
      Controls c;
      c.theta0 = th0;
      c.lambda = 0.05;
      const auto w = mode_weights(s.modes);
      auto h = solve_hover(model, c, HoverOptions{}, s.labels, w);
      ASSERT_TRUE(h.converged);
      ResponseOptions ro;
      ro.rtol_start = 1e-9;
      ro.tolerance = 1e-11;  // the equilibria must agree as closely as the Newton solution of hover
      auto r = solve_periodic(model, c, ro, s.labels, nullptr, w);
      ASSERT_TRUE(r.converged);
      ASSERT_EQ(r.floquet.size(), h.eigenvalues.size());
      for (const auto& e : h.eigenvalues) {
        double best = 1e9;
        for (const auto& f : r.floquet) best = std::min(best, std::hypot(f.real - e.real, f.imag - e.imag));
        // Tolerance: CVODE relative tolerance 1e-9 over one period.
        EXPECT_LT(best, 1e-6) << file << " " << to_string(a) << " eigenvalue " << e.real << " " << e.imag;
      }
    }
  }
}

// The period of each quasilinearization iteration by DOP853 on the interpolated table (the default)
// against CVODE (the integrator of sessions 1-11) and against CVODE at relative tolerance 1e-12, the
// reference: the same iterations, the harmonics and the frozen-H Floquet exponents of the converged
// response (soft- and stiff-in-plane blades, unsteady, mu 0.3; the same controls and N_c 1e-6).
TEST(ResponseQuasilinearization, Dop853PeriodMatchesTightCvode) {
  for (const auto& file : {kSoft, kStiff}) {
    const double th0 = 8 * kDeg;
    auto s = test_util::setup_from_file(file, th0);
    ModelOptions mo;
    mo.aero = AeroModel::unsteady;
    const auto mm = s.model(mo);
    Controls c;
    c.mu = 0.3, c.theta0 = th0, c.theta1s = -4 * kDeg, c.theta1c = 1 * kDeg, c.lambda = 0.02;
    const auto w = mode_weights(s.modes);
    auto solve = [&](ResponseOptions::PeriodIntegrator pi, double rtol) {
      ResponseOptions ro;
      ro.period_integrator = pi;
      if (rtol > 0.0) ro.rtol_start = ro.rtol_min = rtol;
      auto r = solve_periodic(*mm.model, c, ro, s.labels, nullptr, w);
      EXPECT_TRUE(r.converged) << r.failure;
      return r;
    };
    using PI = ResponseOptions::PeriodIntegrator;
    const ResponseResult ref = solve(PI::cvode, 1e-12), dop = solve(PI::dop853, 0.0), cv = solve(PI::cvode, 0.0);
    ASSERT_EQ(dop.iterations, ref.iterations) << file;
    ASSERT_EQ(cv.iterations, ref.iterations) << file;
    for (const auto& h : dop.history) EXPECT_GE(h.period_steps, 72) << file;  // at least the pair 24 + 48
    for (const auto& h : cv.history) EXPECT_EQ(h.period_steps, 0) << file;
    auto harmonics = [&](const ResponseResult& r) {
      return (r.y.c - ref.y.c).cwiseAbs().maxCoeff() / ref.y.c.cwiseAbs().maxCoeff();
    };
    auto exponents = [&](const ResponseResult& r) {
      EXPECT_EQ(r.floquet.size(), ref.floquet.size());
      double d = 0.0;
      for (std::size_t i = 0; i < std::min(r.floquet.size(), ref.floquet.size()); ++i) {
        EXPECT_EQ(r.floquet[i].branch, ref.floquet[i].branch) << file << " exponent " << i;
        d = std::max(d, std::hypot(r.floquet[i].real - ref.floquet[i].real, r.floquet[i].imag - ref.floquet[i].imag));
      }
      return d;
    };
    const double hd = harmonics(dop), hc = harmonics(cv), fd = exponents(dop), fc = exponents(cv);
    std::printf("%s: against CVODE 1e-12: harmonics DOP853 %.1e, CVODE %.1e; Floquet exponents DOP853 %.1e, "
                "CVODE %.1e per rev\n", file.c_str(), hd, hc, fd, fc);
    // The last iteration is integrated to the schedule's rtol (0.01 of the norm before it: 9e-8 on the
    // soft-in-plane blade), an estimate of the error at the period end; measured: harmonics 1.9e-13
    // and 6.3e-14, exponents 6.2e-11 and 2.5e-11 per rev (CVODE at the same schedule: 5.3e-8, 6.2e-9).
    EXPECT_LT(hd, 1e-11) << file;
    EXPECT_LT(fd, 1e-9) << file;
    EXPECT_LE(fd, fc) << file;  // at least as close to the reference as CVODE at the same schedule
  }
}

// Analytic and finite-difference Jacobians (same kernels, same linearization) give the same
// converged response and Floquet exponents.
TEST(ResponseJacobian, AnalyticEqualsFiniteDifference) {
  const double th0 = 8 * kDeg;
  auto s = test_util::setup_from_file(kSoft, th0);
  ModelOptions mo;
  mo.aero = AeroModel::unsteady;
  const auto mm = s.model(mo);
  const BladeModel& model = *mm.model;
  Controls c;
  c.mu = 0.3, c.theta0 = th0, c.theta1s = -5 * kDeg, c.theta1c = 1.5 * kDeg, c.lambda = 0.02;
  const auto w = mode_weights(s.modes);
  ResponseOptions ra, rf;
  ra.tolerance = rf.tolerance = 1e-8;
  rf.jacobian = JacobianMode::fd;
  auto a = solve_periodic(model, c, ra, s.labels, nullptr, w);
  auto f = solve_periodic(model, c, rf, s.labels, nullptr, w);
  ASSERT_TRUE(a.converged);
  ASSERT_TRUE(f.converged);
  EXPECT_LT((a.y.c - f.y.c).cwiseAbs().maxCoeff(), 1e-6);
  ASSERT_EQ(a.floquet.size(), f.floquet.size());
  for (std::size_t i = 0; i < a.floquet.size(); ++i) {
    EXPECT_NEAR(a.floquet[i].real, f.floquet[i].real, 1e-6);
    EXPECT_NEAR(a.floquet[i].imag, f.floquet[i].imag, 1e-6);
  }
}

// Each physical term enters once: in vacuum at zero deflection, the linearization of the projected
// generated inertia and structural loads equals the finite-element modal mass and stiffness. The
// only differences are the section-inertia (I_m2, I_m3) terms the linear element omits (rotary
// inertia of the bending slopes, propeller terms on slopes); they vanish as k_m^2.
TEST(ResponseModel, LinearizationEqualsFiniteElementMatrices) {
  auto run = [](double km_scale) {
    Case c = load_case(kSoft);
    c.blade.properties.km2.scale(km_scale);
    c.blade.properties.km3.scale(km_scale);
    const double th0 = 6 * kDeg;
    const analysis::RotorAnalysis rotor(c);
    ModelOptions mo;
    mo.aerodynamics = false;
    const auto mm = rotor.model(th0, mo);
    const structure::ModeSet& ms = *mm.modes;
    const BladeModel& model = *mm.model;
    Controls ctl;
    ctl.theta0 = th0;
    Evaluation ev;
    const Eigen::VectorXd z = Eigen::VectorXd::Zero(model.modes());
    model.evaluate(z, z, z, 0.0, ctl, {}, true, ev);
    const double dm = (ev.R_ydd - ms.modal_mass()).cwiseAbs().maxCoeff() / ms.modal_mass().cwiseAbs().maxCoeff();
    const double dk = (ev.R_y - ms.modal_stiffness()).cwiseAbs().maxCoeff() / ms.modal_stiffness().cwiseAbs().maxCoeff();
    return std::pair<double, double>(dm, dk);
  };
  const auto [dm1, dk1] = run(1.0);
  const auto [dm2, dk2] = run(0.1);
  // I_m2 ~ 2.7e-4 times int v_x^2 (~8 for the second lag mode) against modal masses ~0.28.
  EXPECT_LT(dm1, 1e-2);
  EXPECT_LT(dk1, 1e-4);
  // Quadratic in k_m: scaling k_m by 0.1 divides the differences by ~100 (>= 50 asserted).
  EXPECT_LT(dm2, dm1 / 50);
  EXPECT_LT(dk2, dk1 / 50 + 1e-12);
}

// The restore kernels of docs/ordering.md 6.5 through the blade model (residual and its Jacobians,
// both aerodynamic models): restore all + restore other - ordered = implicit, both families at once
// (the residual is linear in the section loads); soft_inplane has x_I = 0, so restoring the c.g.
// offset changes nothing, while restoring the foreshortening does; restores are refused where the
// family's loads are not ordered.
TEST(ResponseModel, RestoreKernelsPartitionTheOrderedDifference) {
  const double th0 = 8 * kDeg;
  auto s = test_util::setup_from_file(kSoft, th0);
  Controls c;
  c.mu = 0.3, c.theta0 = th0, c.theta1s = -5 * kDeg, c.theta1c = 1.5 * kDeg, c.lambda = 0.02;
  for (const AeroModel aero : {AeroModel::quasisteady, AeroModel::unsteady}) {
    auto eval = [&](const std::string& formulation, InertiaRestore ir, AeroRestore ar) {
      ModelOptions mo;
      mo.aero = aero;
      if (!formulation.empty()) apply_formulation(formulation, mo);
      if (ir != InertiaRestore::none) mo.inertia_restore = ir;
      if (ar != AeroRestore::none) mo.aero_restore = ar;
      const auto mm = s.model(mo);
      const int m = mm.model->modes();
      Eigen::VectorXd y(m), yd(m), ydd(m);
      for (int k = 0; k < m; ++k) y(k) = 0.02 * std::sin(1.0 + k), yd(k) = 0.01 * std::cos(2.0 + k), ydd(k) = 0.01 * std::sin(3.0 * k);
      std::vector<double> H(mm.model->stations().size(), 0.03);
      Evaluation ev;
      mm.model->evaluate(y, yd, ydd, 2.0, c, H, true, ev);
      return ev;
    };
    const auto imp = eval("implicit", InertiaRestore::none, AeroRestore::none);
    const auto ord = eval("ordered", InertiaRestore::none, AeroRestore::none);
    const auto all = eval("ordered+all", InertiaRestore::none, AeroRestore::none);
    const auto oth = eval("ordered", InertiaRestore::other, AeroRestore::other);
    const auto cg = eval("ordered+cg", InertiaRestore::none, AeroRestore::none);
    const auto fsh = eval("ordered+foreshortening", InertiaRestore::none, AeroRestore::none);
    const double scale = imp.R.cwiseAbs().maxCoeff();
    ASSERT_GT((ord.R - imp.R).cwiseAbs().maxCoeff(), 1e-6 * scale);  // the formulations do differ
    EXPECT_LT((all.R + oth.R - ord.R - imp.R).cwiseAbs().maxCoeff(), 1e-13 * scale);
    for (Eigen::MatrixXd Evaluation::*J : {&Evaluation::R_y, &Evaluation::R_yd, &Evaluation::R_ydd}) {
      const double js = (imp.*J).cwiseAbs().maxCoeff();
      EXPECT_LT(((all.*J) + (oth.*J) - (ord.*J) - (imp.*J)).cwiseAbs().maxCoeff(), 1e-12 * js);
    }
    EXPECT_LT((cg.R - ord.R).cwiseAbs().maxCoeff(), 1e-14 * scale);
    EXPECT_GT((fsh.R - ord.R).cwiseAbs().maxCoeff(), 1e-9 * scale);
  }
  ModelOptions bad;
  bad.loads = LoadsVariant::implicit;
  bad.inertia_restore = InertiaRestore::cg;
  EXPECT_THROW(s.model(bad), std::invalid_argument);
  ModelOptions ts;
  apply_formulation("ordered+drag", ts);
  ts.aero = AeroModel::typical_section;
  EXPECT_THROW(s.model(ts), std::invalid_argument);
  EXPECT_THROW(apply_formulation("ordered+nothing", ts), std::invalid_argument);
}

// The projection of the kernel Jacobians onto the modes (BladeModel::evaluate, docs/performance.md
// section "The linearization") in every branch it has: each aerodynamic model, implicit and ordered loads, the
// reverse-flow switch of 4.29, the axial displacement off, and a mode count other than the case's
// (not the H predictor: its Jacobian keeps dloads/dH fixed, a Newton approximation by design). R_y, R_y*, R_y** against central differences of the same residual
// (finite_difference_jacobians), the pitch columns R_theta against a uniform pitch change and, for
// the typical section, R_TS against changes of H_TS and Q_TS.
TEST(ResponseModel, ProjectedJacobiansMatchCentralDifferencesInEveryBranch) {
  const double th0 = 8 * kDeg;
  struct Variant {
    AeroModel aero;
    LoadsVariant loads;
    ReverseFlow rf;
    bool axial;
    int modes;
  };
  const Variant variants[] = {
      {AeroModel::unsteady, LoadsVariant::implicit, ReverseFlow::eqn_4_31, true, -1},
      {AeroModel::unsteady, LoadsVariant::ordered, ReverseFlow::eqn_4_29, true, -1},
      {AeroModel::quasisteady, LoadsVariant::ordered_report, ReverseFlow::eqn_4_31, false, 4},
      {AeroModel::typical_section, LoadsVariant::implicit, ReverseFlow::eqn_4_31, true, 8},
  };
  for (const Variant& v : variants) {
    auto s = test_util::setup_from_file(kSoft, th0, v.modes);
    ModelOptions mo;
    mo.aero = v.aero;
    mo.loads = v.loads;
    mo.reverse_flow = v.rf;
    mo.axial_displacement = v.axial;
    const auto mm = s.model(mo);
    const BladeModel& model = *mm.model;
    const int m = model.modes(), ns = static_cast<int>(model.stations().size());
    Controls c;
    c.mu = 0.35, c.theta0 = th0, c.theta1s = -5 * kDeg, c.theta1c = 1.5 * kDeg, c.lambda = 0.02;
    const Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(m, 0.03, -0.02), yd = Eigen::VectorXd::LinSpaced(m, -0.02, 0.01),
                          ydd = Eigen::VectorXd::LinSpaced(m, 0.01, -0.004);
    std::vector<double> H;
    if (v.aero == AeroModel::unsteady)
      for (int n = 0; n < ns; ++n) H.push_back(0.01 + 0.0005 * n);
    if (v.aero == AeroModel::typical_section) H = {0.02, 0.9};
    // Retreating side (psi = 250 deg): the reverse-flow region of mu 0.35 crosses inboard stations.
    for (const double psi : {1.1, 250 * kDeg}) {
      Evaluation ev, fd;
      ParameterJacobians pj;
      model.evaluate(y, yd, ydd, psi, c, H, true, ev, 0.0, &pj);
      Evaluation e0;
      model.evaluate(y, yd, ydd, psi, c, H, true, e0);  // without the parameter Jacobians
      EXPECT_EQ((e0.R_y - ev.R_y).cwiseAbs().maxCoeff(), 0.0);
      fd.R = ev.R;
      finite_difference_jacobians(model, y, yd, ydd, psi, c, H, 0.0, 1e-6, fd);
      const Eigen::MatrixXd* an[3] = {&ev.R_y, &ev.R_yd, &ev.R_ydd};
      const Eigen::MatrixXd* nu[3] = {&fd.R_y, &fd.R_yd, &fd.R_ydd};
      for (int a = 0; a < 3; ++a) {
        const double scale = an[a]->cwiseAbs().maxCoeff();
        ASSERT_GT(scale, 0.0);
        // Central differences, relative step 1e-6: truncation and round-off ~1e-9 of the entries.
        EXPECT_LT((*an[a] - *nu[a]).cwiseAbs().maxCoeff(), 1e-7 * scale)
            << to_string(v.aero) << " " << to_string(v.loads) << " psi " << psi << " derivative order " << a;
      }
      // R_theta: a uniform pitch change (theta0 for theta_G; its derivatives have no control of their
      // own, so only column 0 is checked by differences here; test_hhc_sensitivity checks all three).
      const double h = 1e-6;
      Evaluation ep, em;
      Controls cp = c, cm = c;
      cp.theta0 += h, cm.theta0 -= h;
      model.evaluate(y, yd, ydd, psi, cp, H, false, ep);
      model.evaluate(y, yd, ydd, psi, cm, H, false, em);
      const Eigen::VectorXd dth = (ep.R - em.R) / (2 * h);
      EXPECT_LT((dth - pj.R_theta.col(0)).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, dth.cwiseAbs().maxCoeff()))
          << to_string(v.aero) << " psi " << psi;
      if (v.aero == AeroModel::typical_section) {
        for (int k = 0; k < 2; ++k) {
          auto Hp = H, Hm = H;
          Hp[static_cast<std::size_t>(k)] += h, Hm[static_cast<std::size_t>(k)] -= h;
          model.evaluate(y, yd, ydd, psi, c, Hp, false, ep);
          model.evaluate(y, yd, ydd, psi, c, Hm, false, em);
          const Eigen::VectorXd d = (ep.R - em.R) / (2 * h);
          ASSERT_GT(d.cwiseAbs().maxCoeff(), 0.0);
          EXPECT_LT((d - pj.R_TS.col(k)).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, d.cwiseAbs().maxCoeff()));
        }
      }
    }
  }
}

// BladeModel::evaluate_acceleration_jacobian (the hub loads' path): R, R_y** and the station loads
// are bitwise those of evaluate(..., jacobians = true, ...), and evaluate_downwash's Q that of the
// residual evaluation, for the three aerodynamic models, odd and
// even mode counts (the GEMM rows of y** start at another row-panel position for odd m), a
// one-element one-point model (small products), the H predictor, the 4.29 switch and the axial
// displacement off. Bitwise, not to a tolerance: the lean mode runs the same operations on the same
// operands (the accumulation terms of the acceleration columns, the y** rows of W, and the y** rows
// of the same GEMM, started on a register-block boundary), so any difference is a defect of it.
TEST(ResponseModel, AccelerationJacobianAndDownwashModesAreBitwiseTheFullOnes) {
  const double th0 = 8 * kDeg;
  struct Variant {
    AeroModel aero;
    int modes, elements, gauss;
    double h_predictor;
    ReverseFlow rf;
    bool axial;
  };
  const Variant variants[] = {
      {AeroModel::quasisteady, 6, 5, 8, 0.0, ReverseFlow::eqn_4_31, true},
      {AeroModel::unsteady, 6, 5, 8, 0.0, ReverseFlow::eqn_4_31, true},
      {AeroModel::typical_section, 6, 5, 8, 0.0, ReverseFlow::eqn_4_31, true},
      {AeroModel::unsteady, 5, 5, 8, 0.7, ReverseFlow::eqn_4_29, true},
      {AeroModel::quasisteady, 7, 3, 4, 0.0, ReverseFlow::eqn_4_31, false},
      {AeroModel::typical_section, 3, 2, 8, 0.0, ReverseFlow::eqn_4_31, true},
      {AeroModel::quasisteady, 2, 1, 1, 0.0, ReverseFlow::eqn_4_31, true},
      {AeroModel::unsteady, 1, 2, 4, 0.0, ReverseFlow::eqn_4_31, true},
  };
  auto s = test_util::setup_from_file(kSoft, th0);
  auto same = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return a.rows() == b.rows() && a.cols() == b.cols() &&
           std::equal(a.data(), a.data() + a.size(), b.data(), [](double x, double z) {
             return std::memcmp(&x, &z, sizeof x) == 0;
           });
  };
  for (const Variant& v : variants) {
    ModelOptions mo;
    mo.aero = v.aero;
    mo.gauss_per_element = v.gauss;
    mo.reverse_flow = v.rf;
    mo.axial_displacement = v.axial;
    const auto mm = s.rotor->model(th0, mo, v.elements, v.modes);
    const BladeModel& model = *mm.model;
    const int m = model.modes(), ns = static_cast<int>(model.stations().size());
    ASSERT_EQ(m, v.modes);
    Controls c;
    c.mu = 0.35, c.theta0 = th0, c.theta1s = -5 * kDeg, c.theta1c = 1.5 * kDeg, c.lambda = 0.02;
    const Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(m, 0.03, -0.02), yd = Eigen::VectorXd::LinSpaced(m, -0.02, 0.01),
                          ydd = Eigen::VectorXd::LinSpaced(m, 0.01, -0.004);
    std::vector<double> H;
    if (v.aero == AeroModel::unsteady) {
      for (int n = 0; n < ns; ++n) H.push_back(0.01 + 0.0005 * n);
      if (v.h_predictor != 0.0)
        for (int n = 0; n < ns; ++n) H.push_back(0.02 - 0.0003 * n);  // Q_f of the predictor
    }
    if (v.aero == AeroModel::typical_section) H = {0.02, 0.9};
    for (const double psi : {1.1, 250 * kDeg}) {
      Evaluation full, lean, lean_after;
      model.evaluate_acceleration_jacobian(y, yd, ydd, psi, c, H, lean, v.h_predictor);  // before any full one
      model.evaluate(y, yd, ydd, psi, c, H, true, full, v.h_predictor);
      model.evaluate_acceleration_jacobian(y, yd, ydd, psi, c, H, lean_after, v.h_predictor);  // workspace reused
      const std::string what = std::string(to_string(v.aero)) + " m " + std::to_string(m) + " stations " +
                               std::to_string(ns) + " psi " + std::to_string(psi);
      ASSERT_GT(full.R_ydd.cwiseAbs().maxCoeff(), 0.0) << what;
      for (const Evaluation* e : {&lean, &lean_after}) {
        EXPECT_TRUE(same(e->R, full.R)) << what;
        EXPECT_TRUE(same(e->R_ydd, full.R_ydd)) << what;
        EXPECT_EQ(e->R_y.size(), 0) << what;
        EXPECT_EQ(e->R_yd.size(), 0) << what;
        ASSERT_EQ(e->stations.size(), full.stations.size());
        for (std::size_t n = 0; n < full.stations.size(); ++n) {
          const StationLoads &a = e->stations[n], &b = full.stations[n];
          EXPECT_EQ(std::memcmp(a.P, b.P, sizeof a.P), 0) << what << " station " << n;
          EXPECT_EQ(std::memcmp(a.q, b.q, sizeof a.q), 0) << what << " station " << n;
          EXPECT_EQ(std::memcmp(a.elastic, b.elastic, sizeof a.elastic), 0) << what << " station " << n;
          EXPECT_EQ(std::memcmp(&a.Q, &b.Q, sizeof a.Q), 0) << what << " station " << n;
        }
      }
      // evaluate_downwash (hub_station_h): the Q of the residual evaluation, bitwise, and nothing else.
      Evaluation res, dw;
      model.evaluate(y, yd, ydd, psi, c, H, false, res, v.h_predictor);
      model.evaluate_downwash(y, yd, ydd, psi, c, H, dw, v.h_predictor);
      EXPECT_EQ(dw.R.size(), 0) << what;
      ASSERT_EQ(dw.stations.size(), res.stations.size());
      double max_q = 0.0;
      for (std::size_t n = 0; n < res.stations.size(); ++n) {
        EXPECT_EQ(std::memcmp(&dw.stations[n].Q, &res.stations[n].Q, sizeof(double)), 0) << what << " station " << n;
        EXPECT_EQ(dw.stations[n].P[2], 0.0) << what;
        max_q = std::max(max_q, std::fabs(res.stations[n].Q));
      }
      EXPECT_GT(max_q, 0.0) << what;
    }
  }
}
