// The accepted range of the structure (docs/cases.md "Limits", docs/structure.md "Accuracy of the
// eigenproblem"): every stiffness swept over its accepted range (from the parser's lower bound 1e-8
// to the stiffness giving the 1000 /rev cap) against the uncoupled closed forms, the eigenproblem's
// accuracy with stiff directions (issue: a torsion stiffness of 1e10 gave the lag mode at -0.7392
// /rev, a flap stiffness of 1e4 moved the lag mode to 0.8707), and the refusal above the cap.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "hhc/case.hpp"
#include "hhc/structure/modes.hpp"
#include "structure_test_util.hpp"

namespace {

using hhc::structure::Motion;
constexpr double kPi = 3.14159265358979323846;
constexpr int kElements = 5;  // the report's five elements, the cases' value
// The soft-in-plane case's tuned stiffnesses (hhcsim modes cases/soft_inplane.toml): lag 0.735,
// flap 1.123, torsion 3.17 /rev uncoupled.
constexpr double kLag = 0.03044758952, kFlap = 0.01035335874, kTorsion = 0.001016342609;
constexpr double kKm2 = 0.0165, kKm3 = 0.002;  // uniform_blade's radii of gyration

// Cantilever beam: (beta_1 l)^4 = 1.875104069^4, the nonrotating first bending eigenvalue.
const double kBeta4 = std::pow(1.875104068711961, 4);
// Rayleigh quotient of the centrifugal term with the nonrotating cantilever shape: the rotating
// first bending mode satisfies 1 + nu0^2 <= nu^2 <= 1.1933 + nu0^2 (Southwell's lower bound with the
// rigid-string value 1; upper bound: Rayleigh with the nonrotating shape, Southwell coefficient
// 1.193 of a uniform cantilever without offset).
constexpr double kSouthwellUpper = 1.1933;

double sweep_point(double lo, double hi, int i, int n) { return lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)); }

TEST(StructureRange, TorsionSweepMatchesClosedForm) {
  // nu^2 = GJ (pi/2)^2 / I_m + (I_m2 - I_m3) / I_m (uniform, clamped, free tip; docs/structure.md).
  const double Im = kKm2 * kKm2 + kKm3 * kKm3, prop = (kKm2 * kKm2 - kKm3 * kKm3) / Im;
  const double gj_max = (1000.0 * 1000.0 - prop) * Im / (kPi * kPi / 4.0);  // 50 /rev
  const int n = 25;
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const double gj = sweep_point(1e-8, gj_max, i, n);
    const auto b = hhc::test::uniform_blade(kLag, kFlap, gj);
    const double fe = hhc::structure::uncoupled_fundamental(b, kElements, Motion::torsion);
    const double exact = std::sqrt(gj * kPi * kPi / 4.0 / Im + prop);
    worst = std::max(worst, std::abs(fe - exact) / exact);
    // Five quadratic torsion elements: discretization error of sin(pi x / 2) about 1e-6 relative.
    EXPECT_NEAR(fe, exact, 2e-5 * exact) << "GJ " << gj;
    // The coupled modes at zero pitch and x_I = 0 are the uncoupled ones: the stiff torsion must not
    // move the lag and flap modes (the loss of accuracy).
    const auto modes = hhc::structure::compute_modes(b, kElements, 6, 0.0);
    EXPECT_NEAR(modes.mode(0).frequency_per_rev, 0.735, 1e-6) << "GJ " << gj;
  }
  std::printf("torsion sweep: GJ 1e-8 .. %.4g (1000 /rev), %d points, worst relative error %.2e\n", gj_max, n, worst);
}

TEST(StructureRange, FlapAndLagSweepWithinSouthwellBounds) {
  const double ei_max = (1000.0 * 1000.0 - 1.0) / kBeta4;  // flap at about 50 /rev
  const int n = 25;
  double worst_lag_relation = 0.0;
  for (int i = 0; i < n; ++i) {
    const double ei = sweep_point(1e-8, ei_max, i, n);
    const auto b = hhc::test::uniform_blade(ei, ei, kTorsion);
    const double flap = hhc::structure::uncoupled_fundamental(b, kElements, Motion::flap);
    const double lag = hhc::structure::uncoupled_fundamental(b, kElements, Motion::lag);
    const double nu0sq = kBeta4 * ei;
    // Southwell bounds; 1e-4 relative slack for five cubic elements' discretization (upper side).
    EXPECT_GE(flap * flap, (1.0 + nu0sq) * (1.0 - 1e-9)) << "EI " << ei;
    EXPECT_LE(flap * flap, (kSouthwellUpper + nu0sq) * (1.0 + 1e-4)) << "EI " << ei;
    // Lag with the same stiffness: the same equation minus m Omega^2 v, exactly nu_lag^2 = nu_flap^2 - 1.
    const double rel = std::abs(lag * lag - (flap * flap - 1.0)) / (flap * flap);
    worst_lag_relation = std::max(worst_lag_relation, rel);
    EXPECT_LT(rel, 1e-9) << "EI " << ei;  // round-off of the eigenproblem: measured below 1e-12
    // Coupled at zero pitch = uncoupled, even with the other stiffness at the cap.
    const auto stiff_flap = hhc::test::uniform_blade(kLag, ei, kTorsion);
    EXPECT_NEAR(hhc::structure::compute_modes(stiff_flap, kElements, 6, 0.0).mode(0).frequency_per_rev,
                std::min(0.735, flap), 1e-6)
        << "flap EI " << ei;
  }
  std::printf("flap/lag sweep: EI 1e-8 .. %.4g (1000 /rev), %d points, worst |nu_lag^2 - (nu_flap^2 - 1)| / nu_flap^2 %.2e\n",
              ei_max, n, worst_lag_relation);
}

// The reproducers, at the library level (without the range check): the eigenproblem itself
// is now solved accurately far outside the accepted range.
TEST(StructureRange, StiffDirectionsDoNotLoseTheLowModes) {
  const auto torsion = hhc::test::uniform_blade(kLag, kFlap, 1e10);
  const auto m1 = hhc::structure::compute_modes(torsion, kElements, 6, 0.0);
  EXPECT_NEAR(m1.mode(0).frequency_per_rev, 0.735, 1e-6);  // was -0.7392 with the direct solver
  EXPECT_EQ(m1.mode(0).dominant, Motion::lag);
  const auto flap = hhc::test::uniform_blade(kLag, 1e4, kTorsion);
  const auto m2 = hhc::structure::compute_modes(flap, kElements, 6, 0.0);
  EXPECT_NEAR(m2.mode(0).frequency_per_rev, 0.735, 1e-6);  // was 0.8707
}

TEST(StructureRange, AboveTheCapIsRefusedNamingTheStiffness) {
  hhc::Case c;
  c.file = "stiff.toml";
  c.discretization.elements = kElements;
  c.blade = hhc::test::uniform_blade(kLag, kFlap, 1e10);
  try {
    hhc::structure::apply_frequency_targets(c);
    FAIL() << "a torsion fundamental far above 1000 /rev was accepted";
  } catch (const hhc::InputError& e) {
    EXPECT_EQ(e.key(), "blade.properties.torsion_stiffness");
    EXPECT_NE(std::string(e.what()).find("at most 1000 /rev"), std::string::npos) << e.what();
  }
  c.blade = hhc::test::uniform_blade(kLag, kFlap, kTorsion);
  EXPECT_NO_THROW(hhc::structure::apply_frequency_targets(c));
}

}  // namespace
