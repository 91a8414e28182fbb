// Flap trim (report section 3.3.2; docs/trim.md "Flap trim").
//
// References for the closed forms tested here (re-derived in docs/trim.md in the project's sign
// conventions: theta = theta0 + theta1c cos psi + theta1s sin psi + theta_tw r, lambda positive DOWN
// through the disk, beta = beta0 + beta1c cos psi + beta1s sin psi):
//   [J] W. Johnson, Helicopter Theory, Princeton 1980, sections 5.2-5.4 (articulated rigid blade,
//       zero offset, uniform inflow, first-harmonic flapping, no reverse flow) and 9.x (hub moment
//       of a flap-hinge spring: C_My/sigma a = -(nu^2 - 1)/(2 gamma) beta1c);
//   [GM] A. Gessow, G. C. Myers, Aerodynamics of the Helicopter, 1952, thrust coefficient
//       C_T/sigma = a/2 [theta0 (1/3 + mu^2/2) + mu theta1s/2 + lambda/2 + theta_tw (1/4 + mu^2/4)]
//       with lambda positive UP; here lambda is positive down, so the lambda term is -lambda/2.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "hhc/constants.hpp"
#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/structure/modes.hpp"
#include "hhc/trim/flap_trim.hpp"

namespace {

using namespace hhc;
using trim::FlapTrimModel;
using trim::FlapTrimOptions;
using trim::TrimState;

using hhc::kPi;

// A rotor like section 7.1's (gamma 5.5, sigma 0.07, a = 2 pi, C_W 0.005; report section 7.1),
// built in code so the classical tests do not depend on a case file.
Case classical_case(double cd0 = 0.0) {
  Case c;
  c.file = "(test)";
  c.rotor.blades = 4;
  c.rotor.lock_number = 5.5;
  c.rotor.solidity = 0.07;
  c.rotor.lift_curve_slope = 2.0 * kPi;
  c.rotor.cd0 = cd0;
  c.rotor.weight_coefficient = 0.005;
  c.rotor.fuselage_drag_area = 0.01;
  c.rotor.fuselage_offset = 0.3;
  c.blade.chord_over_R = 0.055;
  c.blade.properties.mass = Distribution::uniform(1.0);
  c.blade.properties.ac_offset = Distribution::uniform(0.0);
  return c;
}

// Classical options: small-angle forces, first-harmonic flapping, no reverse flow, no pitch-rate downwash.
FlapTrimOptions classical_options() {
  FlapTrimOptions o;
  o.reverse_flow = false;
  o.harmonics = 1;
  o.pitch_rate_downwash = false;
  o.small_angle = true;
  return o;
}

struct Classical {
  double beta0, beta1c, beta1s, CT_over_sigma, CH_over_sigma_a_2;
};

// [J] 5.2-5.4 for nu = 1 (articulated, zero offset), project signs; derived in docs/trim.md.
Classical classical(double g, double mu, double lam, double th0, double th1c, double th1s, double tw, double a,
                    double cda) {
  Classical k{};
  k.beta0 = g * (th0 / 8.0 * (1 + mu * mu) + tw / 10.0 * (1 + 5.0 / 6.0 * mu * mu) + mu * th1s / 6.0 - lam / 6.0);
  k.beta1c = -th1s - (8.0 / 3.0 * mu * (th0 - 0.75 * lam + 0.75 * mu * th1s + 0.75 * tw)) / (1 - 0.5 * mu * mu);
  k.beta1s = th1c - (4.0 / 3.0 * mu * k.beta0) / (1 + 0.5 * mu * mu);
  // [GM] with lambda positive down.
  k.CT_over_sigma = a / 2 * (th0 * (1.0 / 3 + mu * mu / 2) + mu * th1s / 2 - lam / 2 + tw * (0.25 + mu * mu / 4));
  // H force toward the tail over sigma a / 2 (the same blade-element forces integrated in closed
  // form, docs/trim.md; its terms are those of [J]'s C_H/sigma a, times 2).
  const double b0 = k.beta0, b1c = k.beta1c, b1s = k.beta1s;
  k.CH_over_sigma_a_2 = b0 * b0 * mu / 4 + b0 * b1s / 6 - b0 * th1c / 6 + b1c * b1c * mu / 4 + 0.75 * b1c * lam -
                        b1c * mu * th1s / 4 - b1c * th0 / 3 - b1c * tw / 4 + cda * mu / 2 + lam * mu * th0 / 2 +
                        lam * mu * tw / 4 + lam * th1s / 4;
  return k;
}

// Without reverse flow the blade-element integrands are polynomials in r and trigonometric
// polynomials in psi of low degree: the Gauss and trapezoidal rules are exact, so only round-off
// (~1e-16 relative, summed over ~10^3 nodes) separates the model from the closed forms.
constexpr double kRoundOff = 1e-12;

TEST(FlapTrimClassical, ArticulatedRigidBladeMatchesJohnsonAndGessowMyers) {
  for (double tw : {0.0, -0.14}) {
    Case c = classical_case(0.01);
    c.blade.twist = tw;
    for (double mu : {0.0, 0.1, 0.25, 0.4}) {
      const FlapTrimModel model(c, c.blade, trim::rigid_flap_mode(1.0), mu, classical_options());
      const TrimState s{0.25, -0.06, 0.02, 0.04, 0.05};
      const auto L = model.evaluate(s);
      // Scales for the round-off tolerances: the largest terms of each closed form.
      const double sa2 = 0.5 * c.rotor.solidity * c.rotor.lift_curve_slope, Tscale = s.theta0 / 3;
      const auto k = classical(c.rotor.lock_number, mu, s.lambda, s.theta0, s.theta1c, s.theta1s, tw,
                               c.rotor.lift_curve_slope, c.rotor.cd0 / c.rotor.lift_curve_slope);
      SCOPED_TRACE("mu = " + std::to_string(mu) + ", twist = " + std::to_string(tw));
      EXPECT_NEAR(L.beta0, k.beta0, kRoundOff * std::abs(k.beta0));
      EXPECT_NEAR(L.beta1c, k.beta1c, kRoundOff * std::abs(k.beta0) + 1e-15);
      EXPECT_NEAR(L.beta1s, k.beta1s, kRoundOff * std::abs(k.beta0) + 1e-15);
      EXPECT_NEAR(L.CT / sa2, k.CT_over_sigma * c.rotor.solidity / sa2, kRoundOff * Tscale);
      EXPECT_NEAR(L.CH / sa2, k.CH_over_sigma_a_2, kRoundOff * Tscale);
      // Articulated blade, zero offset, no spring: no hub moment (docs/architecture.md, Validation ladder, rung 7). Scale:
      // the aerodynamic part alone is sigma a/2 * int r f_z ~ CT / 2.
      EXPECT_NEAR(L.CMpitch, 0.0, kRoundOff * sa2 * Tscale);
      EXPECT_NEAR(L.CMroll, 0.0, kRoundOff * sa2 * Tscale);
    }
  }
}

TEST(FlapTrimClassical, HingeSpringHubMomentIsKBetaOverTwo) {
  // Zero-offset spring blade with nu = 1.123 (section 7.1's flap frequency): the hub moment is the
  // spring moment, C_Mpitch = -sigma a (nu^2 - 1)/(2 gamma) beta1c, C_Mroll = +sigma a (nu^2-1)/(2 gamma) beta1s
  // in the project's axes ([J] 9.x; docs/trim.md derives the signs).
  const Case c = classical_case(0.01);
  const double nu = 1.123, mu = 0.3;
  const FlapTrimModel model(c, c.blade, trim::rigid_flap_mode(nu), mu, classical_options());
  const auto L = model.evaluate(TrimState{0.15, -0.06, 0.02, 0.04, 0.05});
  const double k = c.rotor.solidity * c.rotor.lift_curve_slope * (nu * nu - 1) / (2 * c.rotor.lock_number);
  EXPECT_NEAR(L.CMpitch, -k * L.beta1c, kRoundOff * std::abs(k * L.beta0));
  EXPECT_NEAR(L.CMroll, k * L.beta1s, kRoundOff * std::abs(k * L.beta0));
  EXPECT_GT(std::abs(L.CMpitch), 1e-6);  // a real moment, not a trivially zero one
}

TEST(FlapTrimClassical, ElasticArticulatedModeEqualsRigidBlade) {
  // An articulated blade with a zero-offset hinge and no spring has phi = x0, nu = 1 exactly for any
  // EI, and cubic Hermite elements represent it exactly: the finite-element mode must give the
  // rigid-blade loads. Small-angle forces keep every integrand polynomial, so the different radial
  // pieces (5 elements vs 1) integrate exactly; tolerance: the eigenvector's precision (~1e-12).
  Case c = classical_case(0.01);
  Blade b = c.blade;
  b.root.type = RootType::articulated;
  b.properties.lag_stiffness = Distribution::uniform(0.02);
  b.properties.flap_stiffness = Distribution::uniform(0.02);
  b.properties.torsion_stiffness = Distribution::uniform(0.02);
  b.properties.km2 = Distribution::uniform(0.0165);
  b.properties.km3 = Distribution::uniform(0.002);
  b.properties.cg_offset = Distribution::uniform(0.0);
  Case cb = c;
  cb.blade = b;  // no frequency targets: the analysis keeps this blade
  const analysis::RotorAnalysis rotor(cb);
  const auto fm = trim::first_flap_mode(*rotor.modes(0.0, 5, 6));
  EXPECT_NEAR(fm.frequency_per_rev, 1.0, 1e-9);
  FlapTrimOptions o;  // reverse flow, 10 harmonics
  o.small_angle = true;
  const TrimState s{0.15, -0.06, 0.02, 0.04, 0.05};
  const auto a = FlapTrimModel(c, b, fm, 0.35, o).evaluate(s);
  const auto r = FlapTrimModel(c, b, trim::rigid_flap_mode(1.0), 0.35, o).evaluate(s);
  EXPECT_NEAR(a.CT, r.CT, 1e-10 * r.CT);
  EXPECT_NEAR(a.CH, r.CH, 1e-10 * r.CT);
  EXPECT_NEAR(a.beta0, r.beta0, 1e-10 * r.beta0);
  EXPECT_NEAR(a.beta1c, r.beta1c, 1e-10 * r.beta0);
  EXPECT_NEAR(a.beta1s, r.beta1s, 1e-10 * r.beta0);
  // Zero offset, no spring: no hub moment even with reverse flow and higher harmonics (the moment
  // balance of the flap equation holds harmonic by harmonic).
  // Bound: the same eigenvector precision as the loads above (phi_x = 1 - 1e-12 at the tip).
  EXPECT_NEAR(a.CMpitch, 0.0, 1e-10 * r.CT);
  EXPECT_NEAR(a.CMroll, 0.0, 1e-10 * r.CT);
  // Hence 3.19-3.20 do not depend on the cyclic: the trim is undetermined and must say so.
  const auto t = trim::flap_trim(c, b, fm, 0.35, o);
  EXPECT_FALSE(t.converged);
  EXPECT_NE(t.failure.find("singular"), std::string::npos) << t.failure;
}

TEST(FlapTrimReverseFlow, ThrustDecrementMatchesClosedForm) {
  // Flapping suppressed (gamma -> 0 removes the aerodynamic flap forcing, beta_p = 0 the rest), uniform
  // pitch theta0, uniform inflow: reverse flow changes the blade-element lift in r < -mu sin psi
  // from u_T (u_T theta - u_P) to |u_T| (u_T theta - u_P), so
  //   dC_T/(sigma a/2) = -2 <int_0^rho u_T (u_T theta0 - lambda) dr>,  rho = mu |sin psi| on the retreating side
  //                    = -(4 mu^3 theta0 / (9 pi) + lambda mu^2 / 4)              (docs/trim.md).
  Case c = classical_case(0.0);
  c.rotor.lock_number = 1e-12;
  const double mu = 0.4, th0 = 0.15, lam = 0.04;
  FlapTrimOptions o = classical_options();
  // |sin psi|^3 has a jump in its third derivative at psi = pi, 2 pi: the trapezoidal rule is then
  // O(N^-4) accurate: measured relative error 3e-7 at 72 points, 3e-11 at 720; bound 1e-9.
  o.azimuth_points = 720;
  // nu = 3: with gamma -> 0 an undamped nu = 1 blade would be resonant; any other nu gives q -> 0.
  const FlapTrimModel off(c, c.blade, trim::rigid_flap_mode(3.0), mu, o);
  o.reverse_flow = true;
  const FlapTrimModel on(c, c.blade, trim::rigid_flap_mode(3.0), mu, o);
  const TrimState s{th0, 0.0, 0.0, lam, 0.0};
  const double d = (on.evaluate(s).CT - off.evaluate(s).CT) / (0.5 * c.rotor.solidity * c.rotor.lift_curve_slope);
  const double expect = -(4 * mu * mu * mu * th0 / (9 * kPi) + lam * mu * mu / 4);
  EXPECT_LT(d, 0.0);
  EXPECT_NEAR(d, expect, 1e-9 * std::abs(expect));
}

// The soft-in-plane rotor of section 7.1 from its case file, tuned, with its elastic modes.
struct SoftInplane {
  Case c;
  Blade b;
  structure::ModeSet modes;
};
const SoftInplane& soft_inplane() {
  static const SoftInplane s = [] {
    Case c = load_case(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml");
    const analysis::RotorAnalysis rotor(c);
    return SoftInplane{rotor.rotor_case(), rotor.blade(), *rotor.modes(c.collective)};
  }();
  return s;
}

TEST(FlapTrimSoftInplane, UsesTheFirstFlapModeAtTheTunedFrequency) {
  const auto& s = soft_inplane();
  const auto fm = trim::first_flap_mode(s.modes);
  // Section 7.1: flap 1.123/rev uncoupled; at theta = 0 with no offsets the coupled mode is pure
  // flap, so it has the tuned frequency to the tuning tolerance of apply_frequency_targets.
  EXPECT_NEAR(fm.frequency_per_rev, 1.123, 1e-6);
  double phi = 0, phix = 0;
  fm.shape(1.0, phi, phix);
  EXPECT_DOUBLE_EQ(phi, 1.0);
}

TEST(FlapTrimSoftInplane, ConvergesWithResidualsBelow1e10AndSatisfies318To322) {
  const auto& s = soft_inplane();
  for (double mu : {0.0, 0.1, 0.2, 0.3, 0.4}) {
    const auto r = trim::flap_trim(s.c, s.b, s.modes, mu);
    SCOPED_TRACE("mu = " + std::to_string(mu));
    ASSERT_TRUE(r.converged) << r.failure;
    EXPECT_LT(r.residual_norm, 1e-10);
    // Recompute 3.18-3.22 from the returned loads (independently of the solver's packing).
    const auto& x = r.state;
    const double CDf = 0.5 * mu * mu * s.c.rotor.fuselage_drag_area, h = s.c.rotor.fuselage_offset;
    const double CW = s.c.rotor.weight_coefficient;
    EXPECT_LT(std::abs(r.CT + 2 * std::sqrt(mu * mu + x.lambda * x.lambda) * (mu * std::tan(x.alpha) - x.lambda)), 1e-10);
    EXPECT_LT(std::abs(r.CMroll), 1e-10);
    EXPECT_LT(std::abs(r.CMpitch - CDf * h * std::cos(x.alpha) + h * CW * std::sin(x.alpha)), 1e-10);
    EXPECT_LT(std::abs(r.CT * std::cos(x.alpha) + r.CH * std::sin(x.alpha) - CW), 1e-10);
    EXPECT_LT(std::abs(r.CT * std::sin(x.alpha) - r.CH * std::cos(x.alpha) - CDf), 1e-10);
    if (mu > 0.0) {
      EXPECT_GT(x.alpha, 0.0);     // nose-down shaft tilt to propel against the fuselage drag
      EXPECT_LT(x.theta1s, 0.0);   // forward cyclic against the advancing-side lift
    }
  }
}

TEST(FlapTrimSoftInplane, HoverCollectiveIsTheBladeElementMomentumValue) {
  // Hover, no twist, uniform inflow: thrust does not depend on the coning, so C_T = sigma a/2
  // (theta0/3 - lambda/2) with C_T = C_W (alpha = 0, C_H = 0) and lambda = sqrt(C_T/2) (3.18).
  // Small-angle forces (the classical blade element); the default resultant-velocity forms add
  // O(lambda^2 / r^2) terms and the vertical drag component (docs/trim.md reports both).
  const auto& s = soft_inplane();
  FlapTrimOptions o;
  o.small_angle = true;
  const auto r = trim::flap_trim(s.c, s.b, s.modes, 0.0, o);
  ASSERT_TRUE(r.converged) << r.failure;
  const double CW = s.c.rotor.weight_coefficient, sa = s.c.rotor.solidity * s.c.rotor.lift_curve_slope;
  const double lam = std::sqrt(CW / 2), th0 = 3 * (2 * CW / sa + lam / 2);
  // Tolerances: the residual norm is < 1e-12 and the Jacobian entries are O(0.01-1).
  EXPECT_NEAR(r.state.lambda, lam, 1e-10);
  EXPECT_NEAR(r.state.theta0, th0, 1e-9);
  EXPECT_NEAR(r.state.alpha, 0.0, 1e-9);
  EXPECT_NEAR(r.state.theta1s, 0.0, 1e-9);
  EXPECT_NEAR(r.state.theta1c, 0.0, 1e-9);
}

TEST(FlapTrimSoftInplane, ReverseFlowEffectsHaveTheExpectedSignAndGrowWithMu) {
  // In the reverse-flow region (u_T < 0, retreating side) Eqn 4.31 differs from 4.29 by the sign of
  // the circulatory lift: its thrust changes by 2 u_T^2 Q / U < 0 (Q = u_T theta - u_P < 0 there) and its
  // in-plane force opposing rotation by -2 u_T Q u_P / U > 0; on the retreating side that force points
  // forward, so C_H falls. The trim then needs less forward shaft tilt (alpha) and so less inflow.
  // The region covers ~mu^2/8 of the disk: the changes vanish at hover and grow with mu.
  const auto& s = soft_inplane();
  FlapTrimOptions off;
  off.reverse_flow = false;
  const auto fm = trim::first_flap_mode(s.modes);
  {
    const auto on_r = trim::flap_trim(s.c, s.b, s.modes, 0.0);
    const auto off_r = trim::flap_trim(s.c, s.b, s.modes, 0.0, off);
    EXPECT_EQ(on_r.state.theta0, off_r.state.theta0);  // no reverse flow in hover: identical arithmetic
    EXPECT_EQ(on_r.state.lambda, off_r.state.lambda);
  }
  double last_alpha = 0.0, last_lambda = 0.0;
  for (double mu : {0.1, 0.2, 0.3, 0.4}) {
    SCOPED_TRACE("mu = " + std::to_string(mu));
    const auto on_r = trim::flap_trim(s.c, s.b, s.modes, mu);
    const auto off_r = trim::flap_trim(s.c, s.b, s.modes, mu, off);
    ASSERT_TRUE(on_r.converged && off_r.converged);
    // At the same controls: less thrust and less H force with reverse flow.
    const auto Lon = FlapTrimModel(s.c, s.b, fm, mu, FlapTrimOptions{}).evaluate(on_r.state);
    const auto Loff = FlapTrimModel(s.c, s.b, fm, mu, off).evaluate(on_r.state);
    EXPECT_LT(Lon.CT, Loff.CT);
    EXPECT_LT(Lon.CH, Loff.CH);
    const double da = on_r.state.alpha - off_r.state.alpha, dl = on_r.state.lambda - off_r.state.lambda;
    EXPECT_LT(da, last_alpha);
    EXPECT_LT(dl, last_lambda);
    last_alpha = da, last_lambda = dl;
  }
}

TEST(FlapTrimSoftInplane, QuadratureIsConverged) {
  // The resultant-velocity forces are not polynomial (U = sqrt(u_T^2 + u_P^2) nearly kinks at the
  // reverse-flow boundary): default quadrature (72 azimuth points, 8 Gauss points per element piece)
  // against 288 points and 40 radial pieces. Measured: agreement to 1e-7 deg (2e-9 rad) in every
  // control; bound 1e-8 rad (6e-7 deg), far below what the report's figures resolve.
  const auto& s = soft_inplane();
  FlapTrimOptions fine;
  fine.azimuth_points = 288;
  auto fm = trim::first_flap_mode(s.modes);
  fm.breaks.clear();
  for (int k = 0; k <= 40; ++k) fm.breaks.push_back(k / 40.0);  // includes the 5 element boundaries
  const auto a = trim::flap_trim(s.c, s.b, s.modes, 0.4);
  const auto b = trim::flap_trim(s.c, s.b, fm, 0.4, fine);
  ASSERT_TRUE(a.converged && b.converged);
  EXPECT_NEAR(a.state.theta0, b.state.theta0, 1e-8);
  EXPECT_NEAR(a.state.theta1s, b.state.theta1s, 1e-8);
  EXPECT_NEAR(a.state.theta1c, b.state.theta1c, 1e-8);
  EXPECT_NEAR(a.state.lambda, b.state.lambda, 1e-8);
  EXPECT_NEAR(a.state.alpha, b.state.alpha, 1e-8);
}

TEST(FlapTrimSoftInplane, HarmonicTruncationIsConverged) {
  // 10 retained flap harmonics (the default) against 16. Measured: 1e-13 rad at mu = 0.4. Bound
  // 1e-10 rad: the Newton stopping test (residual norm < 1e-12, Jacobian entries O(0.01-1)) leaves
  // each trim state uncertain by ~1e-11.
  const auto& s = soft_inplane();
  FlapTrimOptions hi;
  hi.harmonics = 16;
  hi.azimuth_points = 72;
  const auto a = trim::flap_trim(s.c, s.b, s.modes, 0.4);
  const auto b = trim::flap_trim(s.c, s.b, s.modes, 0.4, hi);
  ASSERT_TRUE(a.converged && b.converged);
  EXPECT_NEAR(a.state.theta0, b.state.theta0, 1e-10);
  EXPECT_NEAR(a.state.theta1s, b.state.theta1s, 1e-10);
  EXPECT_NEAR(a.state.theta1c, b.state.theta1c, 1e-10);
  EXPECT_NEAR(a.state.lambda, b.state.lambda, 1e-10);
  EXPECT_NEAR(a.state.alpha, b.state.alpha, 1e-10);
}

}  // namespace
