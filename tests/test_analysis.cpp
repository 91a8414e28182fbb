// One analysis pipeline (docs/architecture.md): RotorAnalysis tunes once and keeps the tuned blade as
// the one source of every property, caches mode sets by (collective, elements, count), converts trim
// variables into controls in one place, and gives the same numbers as the chain built by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/constants.hpp"
#include "hhc/structure/modes.hpp"

using namespace hhc;

namespace {
const std::string kSoft = std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml";
}  // namespace

// The analysis's case carries the tuned blade (the lag target of section 7.1 moves the lag
// stiffness), everything else of the case unchanged; the tuning notes are kept.
TEST(RotorAnalysis, OwnsTheTunedBladeInItsCase) {
  const Case c = load_case(kSoft);
  const analysis::RotorAnalysis rotor(c);
  const Blade tuned = structure::apply_frequency_targets(c);
  EXPECT_EQ(rotor.blade().properties.lag_stiffness.value, tuned.properties.lag_stiffness.value);
  EXPECT_EQ(rotor.rotor_case().blade.properties.flap_stiffness.value, tuned.properties.flap_stiffness.value);
  EXPECT_NE(rotor.blade().properties.lag_stiffness.value, c.blade.properties.lag_stiffness.value);
  EXPECT_EQ(rotor.blade().chord_over_R, c.blade.chord_over_R);
  EXPECT_EQ(rotor.rotor_case().rotor.lock_number, c.rotor.lock_number);
  EXPECT_FALSE(rotor.tuning_notes().empty());
}

// Mode sets are computed once per (collective, elements, count) and are those of compute_modes.
TEST(RotorAnalysis, CachesModeSetsByCollectiveAndDiscretization) {
  const analysis::RotorAnalysis rotor(load_case(kSoft));
  const auto a = rotor.modes(8 * kDeg), b = rotor.modes(8 * kDeg);
  EXPECT_EQ(a.get(), b.get());
  EXPECT_NE(rotor.modes(6 * kDeg).get(), a.get());
  const auto reduced = rotor.modes(8 * kDeg, 2, 4);
  EXPECT_NE(reduced.get(), a.get());
  EXPECT_EQ(reduced->elements(), 2);
  EXPECT_EQ(reduced->size(), 4);
  const auto direct = structure::compute_modes(rotor.blade(), rotor.rotor_case().discretization.elements,
                                               rotor.rotor_case().discretization.modes, 8 * kDeg);
  ASSERT_EQ(direct.size(), a->size());
  for (int i = 0; i < a->size(); ++i) EXPECT_EQ(direct.mode(i).frequency_per_rev, a->mode(i).frequency_per_rev);
  // Two models with different options share the cached modes.
  response::ModelOptions q, u;
  q.aero = response::AeroModel::quasisteady;
  EXPECT_EQ(rotor.model(8 * kDeg, q).modes.get(), rotor.model(8 * kDeg, u).modes.get());
}

// Trim variables -> controls: mu, lambda, collective and cyclic copied, no HHC, HHC frequency N_b;
// the hover trim's cyclic is zero by symmetry and set exactly.
TEST(RotorAnalysis, ControlsOfATrim) {
  const analysis::RotorAnalysis rotor(load_case(kSoft));
  analysis::TrimSolution t;
  t.method = analysis::TrimMethod::full;
  t.mu = 0.3;
  t.x = {0.02, 0.15, -0.08, 0.03, 0.01};
  const auto c = rotor.controls(t);
  EXPECT_EQ(c.mu, 0.3);
  EXPECT_EQ(c.lambda, 0.02);
  EXPECT_EQ(c.theta0, 0.15);
  EXPECT_EQ(c.theta1s, -0.08);
  EXPECT_EQ(c.theta1c, 0.03);
  EXPECT_EQ(c.hhc_frequency, rotor.rotor_case().rotor.blades);
  EXPECT_EQ(c.hhc.theta_0s, 0.0);
  EXPECT_EQ(c.hhc.theta_cc, 0.0);
  t.method = analysis::TrimMethod::hover;
  t.mu = 0.0;
  const auto h = rotor.controls(t);
  EXPECT_EQ(h.theta1s, 0.0);
  EXPECT_EQ(h.theta1c, 0.0);
  EXPECT_EQ(h.theta0, 0.15);
}

// [blade.damping] modes: a viscous ratio zeta_i on a rotating mode adds 2 zeta_i omega_i M_i to its
// modal damping and nothing elsewhere; in hover it moves that mode's eigenvalue by about
// -zeta_i omega_i (exactly so for an uncoupled mode with a small ratio). The soft-in-plane rotor's
// second lag mode (4.48 /rev), unstable by +0.0023 /rev with quasisteady aerodynamics and no
// structural damping (docs/stability.md), is stable with 1 % of critical damping.
TEST(RotorAnalysis, ModalDampingRatiosDampTheirModes) {
  Case c = load_case(kSoft);
  const analysis::RotorAnalysis plain(c);
  const double zeta = 0.01;
  c.blade.modal_damping_ratio = {0.0, 0.0, 0.0, 0.0, zeta};
  const analysis::RotorAnalysis damped(c);
  const auto a = plain.modes(8 * kDeg), b = damped.modes(8 * kDeg);
  const double omega5 = b->mode(4).frequency_per_rev;
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(b->size(), b->size());
  expected(4, 4) = 2.0 * zeta * omega5 * b->modal_mass()(4, 4);
  EXPECT_LE((b->modal_damping() - a->modal_damping() - expected).cwiseAbs().maxCoeff(), 1e-14 * expected(4, 4));
  EXPECT_EQ(a->modal_mass(), b->modal_mass());

  trim::FullTrimOptions o;
  o.model.aero = response::AeroModel::quasisteady;
  const auto t = plain.trim(analysis::TrimMethod::hover, 0.0, o);
  ASSERT_TRUE(t.converged) << t.failure;
  const auto second_lag = [](const analysis::HoverSolution& h) {
    double re = 1e300;
    for (const auto& e : h.result.eigenvalues)
      if (e.dominant == "lag" && std::abs(e.imag) > 4.0 && std::abs(e.imag) < 5.0) re = e.real;
    return re;
  };
  const double before = second_lag(plain.hover(plain.controls(t), o.model));
  const double after = second_lag(damped.hover(plain.controls(t), o.model));
  ASSERT_LT(before, 1e299);
  ASSERT_LT(after, 1e299);
  EXPECT_GT(before, 0.0);  // the undamped rotor's marginal mode (docs/stability.md)
  EXPECT_LT(after, 0.0);
  // The shift is -zeta omega to within the mode's small flap-torsion coupling (10 %).
  EXPECT_NEAR(after - before, -zeta * omega5, 0.1 * zeta * omega5);
}
