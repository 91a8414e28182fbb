// The Newton trim with the exact sensitivity of the harmonic-balance solution (issue 15, item 2;
// trim::TrimAlgorithm::newton_hb, docs/trim.md "Trim algorithms").
//
// 1. Its trim Jacobian is the derivative of the converged response's trim residuals: against central
//    differences of whole harmonic-balance responses converged to 1e-12, within the error bound of
//    the two difference formulas (derived below from the measured second differences).
// 2. It converges the same equations on the same model as the quasi-Newton trim (accelerator +
//    Broyden) with harmonic-balance responses: both sets of controls satisfy the trim equations
//    (residuals re-evaluated independently, from zero, at inner tolerance 1e-12), and they agree to
//    what those residuals imply, |du| <= ||J^-1|| (|F(u1)| + |F(u2)|) to first order.
// 3. Few, superlinear iterations; a trim that cannot converge ends converged = false.
// Quasisteady and unsteady, the soft-in-plane and stiff-in-plane rotors, mu 0.1 and 0.3.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "hhc/response/periodic.hpp"
#include "hhc/trim/full_trim.hpp"

using namespace hhc;

namespace {

std::string case_path(const std::string& name) { return std::string(HHC_SOURCE_DIR) + "/cases/" + name + ".toml"; }

trim::FullTrimOptions hb_options(response::AeroModel aero, trim::TrimAlgorithm a) {
  trim::FullTrimOptions o;
  o.model.aero = aero;
  o.response.solver = response::PeriodicSolver::harmonic_balance;
  o.algorithm = a;
  return o;
}

Eigen::VectorXd vec(const trim::TrimVariables& x) {
  Eigen::VectorXd v(5);
  v << x.lambda, x.theta0, x.theta1s, x.theta1c, x.alpha;
  return v;
}
trim::TrimVariables vars(const Eigen::VectorXd& v) { return {v(0), v(1), v(2), v(3), v(4)}; }

// FT1..FT5 / C_W of the reported model at x: a harmonic-balance response from zero, converged to
// `tolerance` (Eqn 3.38 norm), and its hub loads with the reported quadrature.
Eigen::VectorXd residuals(const analysis::RotorAnalysis& rotor, double mu, response::AeroModel aero,
                          const Eigen::VectorXd& u, double tolerance = 1e-12) {
  const Case& c = rotor.rotor_case();
  const response::Controls ctl = trim::trimmed_controls(vars(u), mu, c.rotor.blades);
  response::ModelOptions mo;
  mo.aero = aero;
  response::ResponseOptions ro;
  ro.solver = response::PeriodicSolver::harmonic_balance;
  ro.harmonics = c.discretization.harmonics;
  ro.tolerance = tolerance;
  ro.floquet = false;
  const auto rs = rotor.response(ctl, mo, ro, nullptr, response::Linearization::frozen_H);
  EXPECT_TRUE(rs.result.converged) << rs.result.failure;
  const auto f = trim::trim_residuals(c, mu, vars(u), rotor.hub_loads(rs));
  return Eigen::Map<const Eigen::VectorXd>(f.data(), 5);
}

}  // namespace

// 1. The sensitivity Jacobian (reported hub-load quadrature) against central differences of whole
//    converged responses at the soft-in-plane trim, mu 0.3, unsteady.
TEST(NewtonHbTrim, JacobianIsTheDerivativeOfTheConvergedResidualsUnsteady) {
  const analysis::RotorAnalysis rotor(load_case(case_path("soft_inplane")));
  const double mu = 0.3;
  const auto aero = response::AeroModel::unsteady;
  auto o = hb_options(aero, trim::TrimAlgorithm::newton_hb);
  const auto t = rotor.full_trim(mu, o);
  ASSERT_TRUE(t.converged) << t.failure;
  o.jacobian_hub_azimuths = 0;  // the reported quadrature: the exact derivative of F
  Eigen::MatrixXd J, J16;
  ASSERT_TRUE(trim::trim_jacobian_hb(rotor, mu, o, t.x, J));
  o.jacobian_hub_azimuths = 16;  // what the trim uses
  ASSERT_TRUE(trim::trim_jacobian_hb(rotor, mu, o, t.x, J16));
  const Eigen::VectorXd u = vec(t.x), f0 = residuals(rotor, mu, aero, u);
  // Central differences of whole responses, step d = 1e-4: error d^2/6 |F'''| + eps / d, eps the
  // residual error of a response converged to 1e-12 (~1e-12 |dF/dY|, below 1e-10). The sensitivity
  // Jacobian is a forward difference at fixed Y with step h = 1e-6: error h/2 |F''|. |F''| per
  // column from the second difference of the same three responses.
  constexpr double d = 1e-4, h = 1e-6, eps = 1e-10;
  for (int j = 0; j < 5; ++j) {
    Eigen::VectorXd up = u, um = u;
    up(j) += d, um(j) -= d;
    const Eigen::VectorXd fp = residuals(rotor, mu, aero, up), fm = residuals(rotor, mu, aero, um);
    const Eigen::VectorXd cd = (fp - fm) / (2 * d);
    const double F2 = ((fp - 2 * f0 + fm) / (d * d)).cwiseAbs().maxCoeff();
    // F''' is not measured: bounded by F2 / 0.01 rad (the trim variables vary on that scale or slower).
    const double bound = 0.5 * h * F2 + d * d / 6 * (F2 / 0.01) + eps / d;
    const double err = (J.col(j) - cd).cwiseAbs().maxCoeff();
    const double err16 = (J16.col(j) - cd).cwiseAbs().maxCoeff();
    std::cout << "[measured] column " << j << ": |J_hb - J_cd| " << err << " (bound " << bound << "), 16 azimuths "
              << err16 << ", |J_cd| " << cd.cwiseAbs().maxCoeff() << ", |F''| " << F2 << "\n";
    EXPECT_LE(err, bound) << "column " << j;
    // The 16-azimuth loads of the trim's Jacobian: an approximation (aliasing of the blade loads'
    // harmonics >= 15 into the means), measured here; 1e-3 of the column keeps Newton superlinear to
    // the tolerance.
    EXPECT_LE(err16, 1e-3 * cd.cwiseAbs().maxCoeff()) << "column " << j;
  }
}

namespace {

void compare(const std::string& name, double mu, response::AeroModel aero) {
  const analysis::RotorAnalysis rotor(load_case(case_path(name)));
  const auto tn = rotor.full_trim(mu, hb_options(aero, trim::TrimAlgorithm::newton_hb));
  const auto tq = rotor.full_trim(mu, hb_options(aero, trim::TrimAlgorithm::quasi_newton));
  ASSERT_TRUE(tn.converged) << name << " mu " << mu << ": " << tn.failure;
  ASSERT_TRUE(tq.converged) << name << " mu " << mu << ": " << tq.failure;
  EXPECT_EQ(tn.algorithm, trim::TrimAlgorithm::newton_hb);
  EXPECT_EQ(tq.algorithm, trim::TrimAlgorithm::quasi_newton);
  // The same equations on the same model, evaluated independently of either trim.
  const Eigen::VectorXd un = vec(tn.x), uq = vec(tq.x);
  const Eigen::VectorXd fn = residuals(rotor, mu, aero, un), fq = residuals(rotor, mu, aero, uq);
  EXPECT_LT(fn.cwiseAbs().maxCoeff(), 1e-6) << name;
  EXPECT_LT(fq.cwiseAbs().maxCoeff(), 1e-6) << name;
  // F(un) - F(uq) = J (un - uq) + O(|du|^2): |du| <= ||J^-1||_2 (|fn| + |fq|) (1 + 1e-3), the
  // second-order term (|du| |F''| / |J| < 1e-6 relative at |du| < 1e-6) well inside the 1e-3.
  Eigen::MatrixXd J;
  ASSERT_TRUE(trim::trim_jacobian_hb(rotor, mu, hb_options(aero, trim::TrimAlgorithm::newton_hb), tn.x, J));
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  const double inv_norm = 1.0 / svd.singularValues()(4);
  const double bound = inv_norm * (fn.norm() + fq.norm()) * (1 + 1e-3);
  const double du = (un - uq).norm();
  std::cout << "[measured] " << name << " " << response::to_string(aero) << " mu " << mu << ": newton-hb "
            << tn.newton_iterations << " Newton iterations, " << tn.response_evaluations << " responses, "
            << tn.hub_load_evaluations << " hub loads; quasi-newton " << tq.accelerator_evaluations << " + "
            << tq.response_evaluations << " responses; |du| " << du << " (bound " << bound << "), |F| " << fn.norm()
            << " / " << fq.norm() << "; residual history";
  for (double r : tn.residual_history) std::cout << " " << r;
  std::cout << "\n";
  EXPECT_LE(du, bound) << name << " mu " << mu;
  // Few iterations, superlinear: at most 5 Newton steps, the last one reducing the residual at
  // least 100 times (a linear rate would need many more steps from a momentum-theory start).
  EXPECT_LE(tn.newton_iterations, 5);
  const auto& hs = tn.residual_history;
  ASSERT_GE(hs.size(), 2u);
  EXPECT_LT(hs.back(), 1e-2 * hs[hs.size() - 2]);
  EXPECT_LT(hs.back(), 1e-7);  // iterated to 0.1 of the trim tolerance, as the quasi-Newton trim
}

}  // namespace

TEST(NewtonHbTrim, AgreesWithQuasiNewtonSoftInplaneMu03) {
  compare("soft_inplane", 0.3, response::AeroModel::quasisteady);
  compare("soft_inplane", 0.3, response::AeroModel::unsteady);
}

TEST(NewtonHbTrim, AgreesWithQuasiNewtonStiffInplaneMu01) {
  compare("stiff_inplane", 0.1, response::AeroModel::quasisteady);
  compare("stiff_inplane", 0.1, response::AeroModel::unsteady);
}

// A trim that cannot converge (too few responses allowed) ends converged = false with a reason,
// and its last iterate is not presented as trimmed.
TEST(NewtonHbTrim, NonConvergenceIsReported) {
  const analysis::RotorAnalysis rotor(load_case(case_path("soft_inplane")));
  auto o = hb_options(response::AeroModel::quasisteady, trim::TrimAlgorithm::newton_hb);
  o.max_evaluations = 2;
  const auto t = rotor.full_trim(0.3, o, nullptr);
  EXPECT_FALSE(t.converged);
  EXPECT_NE(t.failure.find("newton-hb"), std::string::npos) << t.failure;
  EXPECT_GE(t.residual_norm, o.tolerance);
}

// The selection: harmonic balance as the response solver selects the Newton trim; the default
// solver keeps the accelerator + Broyden trim.
TEST(NewtonHbTrim, SelectedByTheHarmonicBalanceSolver) {
  const analysis::RotorAnalysis rotor(load_case(case_path("soft_inplane")));
  const auto a = rotor.trim(analysis::TrimMethod::full, 0.3, hb_options(response::AeroModel::quasisteady, trim::TrimAlgorithm::automatic));
  EXPECT_TRUE(a.converged) << a.failure;
  EXPECT_EQ(a.algorithm, "newton-hb");
  trim::FullTrimOptions d;
  d.model.aero = response::AeroModel::quasisteady;
  const auto b = rotor.trim(analysis::TrimMethod::full, 0.3, d);
  EXPECT_TRUE(b.converged) << b.failure;
  EXPECT_EQ(b.algorithm, "quasi-newton");
}

// The six cases at every mu of `hhcsim run` but hover (0.1 ... 0.4), both aerodynamic models: the
// Newton trim converges from momentum theory and the reported model's residuals (re-evaluated
// independently from zero) are below the trim criterion. Label `long` (tests/cli/trim.cmake).
TEST(NewtonHbTrim, AllCasesAllMuLong) {
  if (!std::getenv("HHC_LONG_TESTS")) GTEST_SKIP() << "ctest -L long (tests/cli/trim.cmake) runs the sweep";
  for (const char* name : {"soft_inplane", "stiff_inplane", "torsionally_stiff", "articulated_offset5", "hingeless_offset5", "oh6a"}) {
    const analysis::RotorAnalysis rotor(load_case(case_path(name)));
    for (double mu : {0.1, 0.2, 0.3, 0.4})
      for (auto aero : {response::AeroModel::quasisteady, response::AeroModel::unsteady}) {
        const auto t = rotor.full_trim(mu, hb_options(aero, trim::TrimAlgorithm::newton_hb));
        ASSERT_TRUE(t.converged) << name << " mu " << mu << ": " << t.failure;
        const double f = residuals(rotor, mu, aero, vec(t.x)).cwiseAbs().maxCoeff();
        std::cout << "[measured] " << name << " " << response::to_string(aero) << " mu " << mu << ": "
                  << t.newton_iterations << " Newton iterations, " << t.response_evaluations << " responses, "
                  << t.time_reported_s << " s, max |FT|/C_W " << f << (t.continuation.empty() ? "" : " (continuation)")
                  << "\n";
        EXPECT_LT(f, 1e-6) << name << " mu " << mu;
      }
  }
}
