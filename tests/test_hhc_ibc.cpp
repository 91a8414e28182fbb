// Individual blade control (beyond the report; docs/hhc-ibc.md): rotating-frame root-pitch
// harmonics as control inputs. The input set, the IBC pitch and its derivatives, the equivalence of
// fixed-frame HHC at N_b/rev with IBC at N_b-1, N_b, N_b+1 (the pitch, the nonlinear response and the
// exact transfer matrix, to round-off), and the exact transfer matrix of an IBC set against central
// differences of the nonlinear response for the three measurement sets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/hhc/plant.hpp"
#include "hhc/trim/full_trim.hpp"

namespace {

using hhc::control::ControlInputSet;
using hhc::control::IbcInput;
using hhc::control::PitchValue;
using hhc::hhcloop::NonlinearPlant;

constexpr double kPi = 3.14159265358979323846;

struct Fixture {
  std::shared_ptr<const hhc::analysis::RotorAnalysis> rotor;
  hhc::Case c;  // rotor->rotor_case(): the tuned case
  hhc::response::Controls trimmed;
};

// Quasisteady soft-in-plane rotor trimmed at mu = 0.3 on the reported model (the loop's
// configuration; quasisteady for speed).
const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    x.rotor = std::make_shared<const hhc::analysis::RotorAnalysis>(
        hhc::load_case(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml"));
    x.c = x.rotor->rotor_case();
    hhc::trim::FullTrimOptions fo;
    fo.model.aero = hhc::response::AeroModel::quasisteady;
    const auto t = x.rotor->trim(hhc::analysis::TrimMethod::full, 0.3, fo);
    EXPECT_TRUE(t.converged) << t.failure;
    x.trimmed = x.rotor->controls(t);
    return x;
  }();
  return f;
}

hhc::hhcloop::PlantOptions options(const ControlInputSet& inputs, hhc::hhcloop::Objective obj) {
  hhc::hhcloop::PlantOptions po;
  po.model.aero = hhc::response::AeroModel::quasisteady;
  po.response.harmonics = fixture().c.discretization.harmonics;
  po.objective = obj;
  po.inputs = inputs;
  po.warm_start = false;  // every response from the same cold start: the comparisons are of like with like
  return po;
}

}  // namespace

TEST(hhcIbc, InputSetParsing) {
  const auto a = ControlInputSet::parse("ibc:2-6");
  EXPECT_EQ(a.size(), 10);
  EXPECT_EQ(a.names().front(), "ibc_2s");
  EXPECT_EQ(a.names().back(), "ibc_6c");
  EXPECT_EQ(a.spec(), "ibc:2,3,4,5,6");
  const auto b = ControlInputSet::parse("hhc+ibc:2");
  EXPECT_EQ(b.size(), 8);
  EXPECT_EQ(b.names()[0], "theta_0s");
  EXPECT_EQ(b.names()[6], "ibc_2s");
  EXPECT_TRUE(ControlInputSet::parse("hhc").is_full_hhc());
  EXPECT_EQ(ControlInputSet::parse("ibc:2,4-5").ibc_orders(), (std::vector<int>{2, 4, 5}));
  for (const char* bad : {"", "ibc", "ibc:", "ibc:0", "ibc:3-2", "ibc:2,2", "ibc:2-x", "hhc+", "ibc:21", "IBC:2"})
    EXPECT_THROW(ControlInputSet::parse(bad), std::invalid_argument) << bad;
  // Report-convention signs flip only the HHC cosine components.
  const Eigen::VectorXd s = b.report_convention_signs();
  EXPECT_EQ(s(1), -1.0);
  EXPECT_EQ(s(3), -1.0);
  EXPECT_EQ(s(5), -1.0);
  EXPECT_EQ(s(6), 1.0);
  EXPECT_EQ(s(7), 1.0);
}

// The IBC pitch and its psi-derivatives against central differences (h = 1e-4: truncation
// ~h^2 f''' ~ 1e-8 x 216 for 6/rev, round-off 1e-16/h = 1e-12; tolerance 1e-5 relative).
TEST(hhcIbc, PitchDerivatives) {
  const IbcInput in = {{2, 0.3, -0.1}, {5, 0.05, 0.2}, {6, -0.02, 0.04}};
  const double h = 1e-4;
  for (double psi : {0.0, 0.7, 2.1, 4.0, 5.9}) {
    const PitchValue v = hhc::control::evaluate(in, psi), p = hhc::control::evaluate(in, psi + h),
                     m = hhc::control::evaluate(in, psi - h);
    double direct = 0.0;
    for (const auto& k : in) direct += k.s * std::sin(k.order * psi) + k.c * std::cos(k.order * psi);
    EXPECT_NEAR(v.theta, direct, 1e-15);
    EXPECT_NEAR(v.dtheta, (p.theta - m.theta) / (2 * h), 1e-5 * (1 + std::abs(v.dtheta)));
    EXPECT_NEAR(v.ddtheta, (p.dtheta - m.dtheta) / (2 * h), 1e-5 * (1 + std::abs(v.ddtheta)));
  }
}

// theta_HH of 6.88 at N_b/rev equals the IBC pitch at N_b-1, N_b, N_b+1 of M theta (product to sum):
// value and both derivatives to round-off at every azimuth.
TEST(hhcIbc, HhcEqualsIbcPitch) {
  std::mt19937_64 rng(6);
  std::normal_distribution<double> nd(0.0, 1.0);
  const ControlInputSet hhc = ControlInputSet::hhc(), ibc = ControlInputSet({}, {3, 4, 5});
  const Eigen::MatrixXd M = hhc::control::hhc_to_ibc_matrix();
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd th(6);
    for (int k = 0; k < 6; ++k) th(k) = nd(rng);
    const Eigen::VectorXd tb = M * th;
    for (int j = 0; j < 64; ++j) {
      const double psi = 2 * kPi * j / 64;
      const PitchValue a = hhc.pitch(th, 4.0, psi), b = ibc.pitch(tb, 4.0, psi);
      worst = std::max({worst, std::abs(a.theta - b.theta), std::abs(a.dtheta - b.dtheta) / 5,
                        std::abs(a.ddtheta - b.ddtheta) / 25});
    }
  }
  std::printf("[measured] HHC = IBC(3,4,5) pitch: max difference %.2e (per unit theta)\n", worst);
  EXPECT_LT(worst, 1e-14);  // a few ulps of O(1) sums of sines
}

// The nonlinear plant with the six HHC inputs at theta and with the IBC inputs 3, 4, 5/rev at
// M theta gives the same response and loads, and the exact transfer matrices satisfy
// T_hhc = T_ibc M. The pitch agrees to round-off (previous test), but the periodic solve is an
// adaptive integration iterated to a tolerance: a 1e-15 change of the pitch can change the step
// sequence, so the two responses agree to the solver tolerance, not to round-off. Shown at the
// default tolerances (N_c 1e-6, CVODE rtol 1e-6 .. 1e-11) and at tight ones (N_c 1e-11, rtol 1e-12):
// the difference falls with the tolerance.
TEST(hhcIbc, HhcEqualsIbcOnTheNonlinearModel) {
  const Fixture& f = fixture();
  const Eigen::MatrixXd M = hhc::control::hhc_to_ibc_matrix();
  Eigen::VectorXd th(6);
  th << 0.4, -0.3, 0.25, 0.5, -0.2, 0.35;  // deg, ~1 deg of 4/rev pitch
  const auto obj = hhc::hhcloop::Objective::root_shears;
  for (bool tight : {false, true}) {
    auto oh = options(ControlInputSet::hhc(), obj), oi = options(ControlInputSet({}, {3, 4, 5}), obj);
    if (tight)
      for (auto* o : {&oh, &oi}) {
        o->response.tolerance = 1e-11;
        o->response.rtol_start = o->response.rtol_min = 1e-12;
      }
    NonlinearPlant ph(*f.rotor, f.trimmed, oh);
    NonlinearPlant pi(*f.rotor, f.trimmed, oi);
    const auto& eh = ph.evaluate(th);
    const auto& ei = pi.evaluate(M * th);
    ASSERT_TRUE(eh.converged) << eh.diagnostics.failure;
    ASSERT_TRUE(ei.converged) << ei.diagnostics.failure;
    const Eigen::VectorXd hh = hhc::hhcloop::measure_harmonics(eh.loads, hhc::hhcloop::Objective::shears_moments);
    const Eigen::VectorXd hi = hhc::hhcloop::measure_harmonics(ei.loads, hhc::hhcloop::Objective::shears_moments);
    const double dhub = (hh - hi).cwiseAbs().maxCoeff() / hh.cwiseAbs().maxCoeff();
    const double droot = (eh.Z - ei.Z).cwiseAbs().maxCoeff() / eh.Z.cwiseAbs().maxCoeff();
    const double dp = std::abs(eh.loads.CP - ei.loads.CP) / std::abs(eh.loads.CP);
    std::printf("[measured] HHC = IBC(3,4,5), %s tolerances: 12 hub loads %.2e, 18 root shears %.2e, CP %.2e (relative)\n",
                tight ? "tight" : "default", dhub, droot, dp);
    // Default: a fraction of N_c = 1e-6 (observed 1.8e-7 .. 7.9e-7 on the reported-model trim). Tight:
    // round-off amplified by the solve (observed 3.3e-13 .. 6.4e-13); 1e-10 leaves room for the platform.
    const double tol = tight ? 1e-10 : 2e-6;
    EXPECT_LT(dhub, tol);
    EXPECT_LT(droot, tol);
    EXPECT_LT(dp, tol);
    if (tight) continue;
    for (auto o2 : {hhc::hhcloop::Objective::shears_moments, hhc::hhcloop::Objective::root_shears}) {
      NonlinearPlant qh(*f.rotor, f.trimmed, options(ControlInputSet::hhc(), o2));
      NonlinearPlant qi(*f.rotor, f.trimmed, options(ControlInputSet({}, {3, 4, 5}), o2));
      const auto Th = qh.transfer_exact(Eigen::VectorXd::Zero(6));
      const auto Ti = qi.transfer_exact(Eigen::VectorXd::Zero(6));
      ASSERT_TRUE(Th.converged) << Th.diagnostics.failure;
      ASSERT_TRUE(Ti.converged) << Ti.diagnostics.failure;
      const double dT = (Th.T - Ti.T * M).cwiseAbs().maxCoeff() / Th.T.cwiseAbs().maxCoeff();
      std::printf("[measured] HHC = IBC(3,4,5), %d loads: |T_hhc - T_ibc M| / max|T| = %.2e\n",
                  hhc::hhcloop::measurement_size(o2), dT);
      // The sensitivity is one linear periodic solve at CVODE rtol 1e-10 (SensitivityOptions) about
      // responses that differ at the solver tolerance: observed 2.1e-10; 1e-8 allows for the platform.
      EXPECT_LT(dT, 1e-8);
    }
  }
}

// The exact transfer matrix of IBC 2-6/rev (sensitivity of the periodic solution) against central
// differences of the nonlinear response (h = 0.02 deg), for the 12 loads of 10.2 and the 18 root
// shears. The two differ by O(h^2) and by the response tolerance / h (1e-6 / 0.02 = 5e-5 of |Z|;
// observed 2.5e-5 and 4.6e-5): 1e-3 of max |T|.
TEST(hhcIbc, ExactTransferOfIbcMatchesCentralDifferences) {
  const Fixture& f = fixture();
  const ControlInputSet ibc = ControlInputSet::parse("ibc:2-6");
  for (auto obj : {hhc::hhcloop::Objective::shears_moments, hhc::hhcloop::Objective::root_shears}) {
    NonlinearPlant p(*f.rotor, f.trimmed, options(ibc, obj));
    const auto ex = p.transfer_exact(Eigen::VectorXd::Zero(10));
    const auto cd = hhc::hhcloop::transfer_matrix_central(p, Eigen::VectorXd::Zero(10), 0.02);
    ASSERT_TRUE(ex.converged) << ex.diagnostics.failure;
    ASSERT_TRUE(cd.converged) << cd.diagnostics.failure;
    ASSERT_EQ(ex.T.rows(), hhc::hhcloop::measurement_size(obj));
    ASSERT_EQ(ex.T.cols(), 10);
    const double rel = (ex.T - cd.T).cwiseAbs().maxCoeff() / ex.T.cwiseAbs().maxCoeff();
    std::printf("[measured] IBC 2-6, %d loads: |T_exact - T_central| / max|T| = %.2e\n",
                hhc::hhcloop::measurement_size(obj), rel);
    EXPECT_LT(rel, 1e-3);
  }
}
