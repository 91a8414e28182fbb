// The trim converges the model it reports (issue 14, item 1): the trim equations 3.18-3.22 / C_W
// evaluated with the loads of the reported response -- the case's elements, modes and harmonics,
// converged to the trim's inner tolerance from the trim's last response, its hub loads by
// compute_hub_loads as `hhcsim response` and `hhcsim run` report them -- are each below 1e-6 (the
// trim tolerance; the inner tolerance 1e-9 is 1e-3 of it). Hover: the same with the hover
// equilibrium `hhcsim hover` reports. The default suite runs a subset; the sweep over the six cases
// at every mu of `hhcsim run` (0, 0.1, 0.2, 0.3, 0.4) and both aerodynamic models runs with ctest
// label `long` (tests/cli/trim.cmake sets HHC_LONG_TESTS).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "hhc/trim/full_trim.hpp"

using namespace hhc;

namespace {

Eigen::VectorXd pack(const trim::TrimVariables& x) {
  Eigen::VectorXd v(5);
  v << x.lambda, x.theta0, x.theta1s, x.theta1c, x.alpha;
  return v;
}

std::string case_path(const std::string& name) { return std::string(HHC_SOURCE_DIR) + "/cases/" + name + ".toml"; }

// The reported response of a trim, as hhcsim response / run compute it (the pipeline's response on
// the case's discretization, converged to the trim's inner tolerance from the trim's response, its
// hub loads with the equations-of-motion stations); returns max |FT| / C_W.
double reported_residual(const analysis::RotorAnalysis& rotor, double mu, const trim::FullTrimResult& t,
                         response::AeroModel aero, double* CT = nullptr) {
  const Case& c = rotor.rotor_case();
  const response::Controls ctl = trim::trimmed_controls(t.x, mu, c.rotor.blades);
  response::ModelOptions mo;
  mo.aero = aero;
  response::ResponseOptions ro;
  ro.harmonics = c.discretization.harmonics;
  ro.tolerance = trim::FullTrimOptions{}.inner_tolerance;
  const bool warm = t.y.rows() == c.discretization.modes && t.y.harmonics() == ro.harmonics;
  const auto rs = rotor.response(ctl, mo, ro, warm ? &t.y : nullptr);
  EXPECT_TRUE(rs.result.converged) << rs.result.failure;
  const auto h = rotor.hub_loads(rs);
  if (CT) *CT = h.CT;
  double mx = 0;
  for (double v : trim::trim_residuals(c, mu, t.x, h)) mx = std::max(mx, std::fabs(v));
  return mx;
}

void check_case(const std::string& name, double mu, response::AeroModel aero,
                trim::TrimAccelerator accelerator = trim::TrimAccelerator::harmonic_balance) {
  const analysis::RotorAnalysis rotor(load_case(case_path(name)));
  const Case& c = rotor.rotor_case();
  trim::FullTrimOptions o;
  o.model.aero = aero;
  o.accelerator = accelerator;
  const auto t = rotor.full_trim(mu, o);
  ASSERT_TRUE(t.converged) << name << " mu " << mu << ": " << t.failure;
  double CT = 0;
  const double res = reported_residual(rotor, mu, t, aero, &CT);
  std::cout << "[measured] " << name << " " << response::to_string(aero) << " mu " << mu << ": " << t.model_label
            << ", " << t.accelerator_evaluations << " accelerator (" << t.accelerator << ") + " << t.response_evaluations
            << " reported responses (" << t.jacobian_refreshes << " FD Jacobians), " << t.time_accelerator_s << " + "
            << t.time_reported_s << " s; trim residual " << t.residual_norm << ", reported max |FT|/C_W " << res
            << ", C_T/C_W " << CT / c.rotor.weight_coefficient << "\n";
  EXPECT_LT(t.residual_norm, 1e-6);
  EXPECT_LT(res, 1e-6) << name << " mu " << mu;  // the criterion, from the reported loads
}

}  // namespace

// The accelerator of the quasi-Newton trim (docs/trim.md, "The accelerator"): the Newton trim with the
// harmonic-balance sensitivity on the same reported model (the default) or the reduced model.
// Both converge the same quasilinearization residuals, so their trims differ by what the tolerance
// allows: |du| <= ||J^-1|| (|F_a| + |F_b|), J the trim Jacobian, F the final residuals of each.
TEST(TrimReported, AcceleratorsConvergeTheSameTrim) {
  const analysis::RotorAnalysis rotor(load_case(case_path("soft_inplane")));
  for (auto aero : {response::AeroModel::quasisteady, response::AeroModel::unsteady}) {
    trim::FullTrimOptions o;
    o.model.aero = aero;
    EXPECT_EQ(o.accelerator, trim::TrimAccelerator::harmonic_balance);  // the default
    const auto a = rotor.full_trim(0.3, o);
    ASSERT_TRUE(a.converged) << a.failure;
    EXPECT_EQ(a.algorithm, trim::TrimAlgorithm::quasi_newton);
    EXPECT_EQ(a.accelerator, "newton-hb");
    o.accelerator = trim::TrimAccelerator::reduced;
    const auto b = rotor.full_trim(0.3, o);
    ASSERT_TRUE(b.converged) << b.failure;
    EXPECT_EQ(b.accelerator, "reduced");
    Eigen::MatrixXd J;
    ASSERT_TRUE(trim::trim_jacobian_hb(rotor, 0.3, o, a.x, J));
    const Eigen::VectorXd ua = pack(a.x), ub = pack(b.x);
    const double bound = J.inverse().norm() * (a.residual_norm + b.residual_norm);
    std::cout << "[measured] soft_inplane " << response::to_string(aero) << " mu 0.3: newton-hb accelerator "
              << a.accelerator_evaluations << " + " << a.response_evaluations << " responses, reduced "
              << b.accelerator_evaluations << " + " << b.response_evaluations << "; |du| " << (ua - ub).norm()
              << " rad (bound " << bound << ")\n";
    EXPECT_LE((ua - ub).norm(), bound);
    // The quasilinearization responses the Broyden iteration needs after the harmonic-balance trim.
    EXPECT_LE(a.response_evaluations, 3);
  }
}

// The example: hover, torsionally stiff rotor (C_T was 4 % below C_W with the reduced trim,
// whose four modes had no torsion mode).
TEST(TrimReported, TorsionallyStiffHoverThrustEqualsWeight) {
  check_case("torsionally_stiff", 0.0, response::AeroModel::unsteady);
}

TEST(TrimReported, SoftInplaneForwardFlight) {
  check_case("soft_inplane", 0.3, response::AeroModel::quasisteady);
  check_case("soft_inplane", 0.3, response::AeroModel::unsteady);
}

TEST(TrimReported, OH6AForwardFlight) { check_case("oh6a", 0.2, response::AeroModel::unsteady); }

// The hover trim on the constant-coefficient equilibrium of `hhcsim hover`.
TEST(TrimReported, HoverEquilibriumThrustEqualsWeight) {
  for (const char* name : {"soft_inplane", "torsionally_stiff"}) {
    const analysis::RotorAnalysis rotor(load_case(case_path(name)));
    const Case& c = rotor.rotor_case();
    trim::FullTrimOptions o;
    const auto t = rotor.trim(analysis::TrimMethod::hover, 0.0, o);
    ASSERT_TRUE(t.converged) << t.failure;
    EXPECT_TRUE(t.trims_reported);
    const auto hs = rotor.hover(rotor.controls(t), o.model);
    ASSERT_TRUE(hs.result.converged);
    const auto h = rotor.hub_loads(hs);
    double mx = 0;
    for (double v : trim::trim_residuals(c, 0.0, t.x, h)) mx = std::max(mx, std::fabs(v));
    std::cout << "[measured] " << name << " hover: theta0 " << t.x.theta0 * 180 / M_PI << " deg, " << t.evaluations
              << " equilibria, max |FT|/C_W " << mx << ", C_T/C_W " << h.CT / c.rotor.weight_coefficient << "\n";
    EXPECT_LT(mx, 1e-6);
  }
}

// The reduced model used as the accelerator contains the lowest lag, flap and torsion modes; the
// report's reduced trim (--trim-model reduced) stays available and is labelled.
TEST(TrimReported, ReducedTrimModelIsExplicitAndLabelled) {
  const analysis::RotorAnalysis rotor(load_case(case_path("soft_inplane")));
  trim::FullTrimOptions o;
  o.trim_model = trim::TrimModel::reduced;
  o.model.aero = response::AeroModel::quasisteady;
  const auto t = rotor.full_trim(0.3, o);
  ASSERT_TRUE(t.converged) << t.failure;
  EXPECT_NE(t.model_label.find("reduced"), std::string::npos);
  EXPECT_NE(t.model_label.find("does not trim the reported model"), std::string::npos);
  EXPECT_EQ(t.y.rows(), 4);        // 4 modes
  EXPECT_EQ(t.y.harmonics(), 2);   // 2 harmonics
  EXPECT_EQ(t.accelerator_evaluations, 0);
  // Its controls do not trim the reported model (the issue: FT4 -0.8 % for this rotor at mu = 0.3).
  const double res = reported_residual(rotor, 0.3, t, response::AeroModel::quasisteady);
  std::cout << "[measured] soft_inplane quasisteady mu 0.3, reduced trim: reported max |FT|/C_W " << res << "\n";
  EXPECT_GT(res, 1e-3);
}

TEST(TrimReported, AllCasesAllMuLong) {
  if (!std::getenv("HHC_LONG_TESTS")) GTEST_SKIP() << "ctest -L long (tests/cli/trim.cmake) runs the sweep";
  for (const char* name : {"soft_inplane", "stiff_inplane", "torsionally_stiff", "articulated_offset5",
                           "hingeless_offset5", "oh6a"})
    for (double mu : {0.0, 0.1, 0.2, 0.3, 0.4})
      for (auto aero : {response::AeroModel::quasisteady, response::AeroModel::unsteady})
        for (auto acc : {trim::TrimAccelerator::reduced, trim::TrimAccelerator::harmonic_balance})
          check_case(name, mu, aero, acc);
}
