// The report's rotors (cases/*.toml) reproduce their stated frequencies (sections 7.1, 10.1, 11.2).
// Report numbers are transcribed here with their source; the tests read nothing outside the repository.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/structure/modes.hpp"

using namespace hhc;
using namespace hhc::structure;

namespace {

std::string case_path(const std::string& name) { return std::string(HHC_SOURCE_DIR) + "/cases/" + name; }

struct Solved {
  Case c;
  Blade blade;
  UncoupledFundamentals u;
  ModeSet modes;
};

Solved solve(const std::string& name) {
  const hhc::analysis::RotorAnalysis rotor(load_case(case_path(name)));
  const Case& c = rotor.rotor_case();
  return Solved{c, rotor.blade(), uncoupled_fundamentals(rotor.blade(), c.discretization.elements),
                *rotor.modes(c.collective)};
}

// Tuned frequencies are solved to ~1e-14 relative by bisection; 1e-9 allows for its stopping rule.
constexpr double kTuned = 1e-9;

}  // namespace

TEST(structure_rotors, SoftInPlaneTunedToSection71) {
  // Section 7.1: uncoupled rotating fundamentals lag 0.735, flap 1.123, torsion 3.17 /rev.
  const Solved s = solve("soft_inplane.toml");
  EXPECT_NEAR(s.u.lag, 0.735, kTuned);
  EXPECT_NEAR(s.u.flap, 1.123, kTuned);
  EXPECT_NEAR(s.u.torsion, 3.17, kTuned);
  EXPECT_EQ(s.c.discretization.elements, 5);
  // At zero pitch and no offsets the coupled modes are the uncoupled ones: 1L, 1F, 1T first.
  EXPECT_EQ(s.modes.mode(0).dominant, Motion::lag);
  EXPECT_EQ(s.modes.mode(1).dominant, Motion::flap);
  EXPECT_EQ(s.modes.mode(2).dominant, Motion::torsion);
  EXPECT_NEAR(s.modes.mode(0).frequency_per_rev, 0.735, 1e-8);  // same eigenproblem, sub-block
}

TEST(structure_rotors, StiffInPlaneAndTorsionallyStiff) {
  // Section 7.1: stiff-in-plane lag 1.42 /rev; section 7.2: torsionally stiff torsion 6.4 /rev.
  const Solved st = solve("stiff_inplane.toml");
  EXPECT_NEAR(st.u.lag, 1.42, kTuned);
  EXPECT_NEAR(st.u.flap, 1.123, kTuned);
  EXPECT_NEAR(st.u.torsion, 3.17, kTuned);
  const Solved ts = solve("torsionally_stiff.toml");
  EXPECT_NEAR(ts.u.lag, 0.735, kTuned);
  EXPECT_NEAR(ts.u.flap, 1.123, kTuned);
  EXPECT_NEAR(ts.u.torsion, 6.4, kTuned);
}

TEST(structure_rotors, HingelessAndArticulatedOffsetSection101) {
  // Section 10.1: with the soft-in-plane stiffnesses and a root offset of 5% of the elastic length,
  // the hingeless blade has 0.783 / 1.158 / 3.176 /rev (lag / flap / torsion) and the articulated
  // blade 0.274 / 1.037 / 3.176 /rev. Required agreement: 0.5% (the criterion; the report
  // quotes 3 decimals and its own discretization and tuning are not known exactly).
  const Solved h = solve("hingeless_offset5.toml");
  const Solved a = solve("articulated_offset5.toml");
  const Solved base = solve("soft_inplane.toml");
  // Stiffnesses are the soft-in-plane ones, unchanged.
  EXPECT_DOUBLE_EQ(h.blade.properties.lag_stiffness.at(0.5), base.blade.properties.lag_stiffness.at(0.5));
  EXPECT_DOUBLE_EQ(a.blade.properties.flap_stiffness.at(0.5), base.blade.properties.flap_stiffness.at(0.5));
  EXPECT_DOUBLE_EQ(a.blade.properties.torsion_stiffness.at(0.5), base.blade.properties.torsion_stiffness.at(0.5));
  EXPECT_NEAR(h.u.lag, 0.783, 0.005 * 0.783);
  EXPECT_NEAR(h.u.flap, 1.158, 0.005 * 1.158);
  EXPECT_NEAR(h.u.torsion, 3.176, 0.005 * 3.176);
  EXPECT_NEAR(a.u.lag, 0.274, 0.005 * 0.274);
  EXPECT_NEAR(a.u.flap, 1.037, 0.005 * 1.037);
  EXPECT_NEAR(a.u.torsion, 3.176, 0.005 * 3.176);
  // Eqn 10.1 damper reached the hinge.
  EXPECT_DOUBLE_EQ(a.blade.root.lag_hinge.damper, 0.02);
  EXPECT_EQ(a.blade.root.type, RootType::articulated);
}

TEST(structure_rotors, Section101MatchesToThreeDecimalsWithRef8BaseFrequencies) {
  // Explanation of the residual 0.3% in 1L (docs/cases.md): the section 10.1 hingeless numbers
  // 0.783 / 1.158 / 3.176 /rev follow to their last digit if the e1 = 0 base blade has
  // 0.732 / 1.125 / 3.176 /rev instead of section 7.1's 0.735 / 1.123 / 3.17 (0.732 / 1.125 are the
  // soft-in-plane values of Ref. 8's group). A hypothesis check, not the case file's tuning.
  Case c = load_case(case_path("hingeless_offset5.toml"));
  c.targets.lag->per_rev = 0.732;
  c.targets.flap->per_rev = 1.125;
  c.targets.torsion->per_rev = 3.176;
  const UncoupledFundamentals u = uncoupled_fundamentals(apply_frequency_targets(c), c.discretization.elements);
  // 0.0005: half a unit in the report's third decimal.
  EXPECT_NEAR(u.lag, 0.783, 0.0005);
  EXPECT_NEAR(u.flap, 1.158, 0.0005);
  EXPECT_NEAR(u.torsion, 3.176, 0.0005);
}

TEST(structure_rotors, OH6ASimplifiedTable112) {
  // Table 11.2, simplified model: 1L 0.441, 1F 1.028, 1T 3.144 /rev (coupled, at zero collective
  // at 3/4 radius, section 11.1). 1L and 1T are tuning targets (hinge and pitch springs).
  const Solved s = solve("oh6a.toml");
  int lag = -1, flap = -1, torsion = -1;
  for (int i = 0; i < s.modes.size(); ++i) {
    const Motion m = s.modes.mode(i).dominant;
    if (m == Motion::lag && lag < 0) lag = i;
    if (m == Motion::flap && flap < 0) flap = i;
    if (m == Motion::torsion && torsion < 0) torsion = i;
  }
  ASSERT_GE(lag, 0);
  ASSERT_GE(flap, 0);
  ASSERT_GE(torsion, 0);
  EXPECT_NEAR(s.modes.mode(lag).frequency_per_rev, 0.441, kTuned);
  EXPECT_NEAR(s.modes.mode(torsion).frequency_per_rev, 3.144, kTuned);
  // 1F is not tuned: an articulated blade's 1F is set by the hinge offset (5.5 in) and the mass
  // distribution (ours uniform). 0.5%: the uniform-mass rigid-blade value is 1.0267 /rev.
  EXPECT_NEAR(s.modes.mode(flap).frequency_per_rev, 1.028, 0.005 * 1.028);
  // Table 11.1: collective zero at 3/4 radius with -9 deg linear twist -> root pitch +6.67 deg.
  const double x75 = 0.75 * (1.0 + s.c.blade.root_offset) - s.c.blade.root_offset;
  EXPECT_NEAR(s.c.collective + s.c.blade.twist * x75, 0.0, 1e-15);
  EXPECT_NEAR(s.c.blade.twist, -9.0 * 3.14159265358979323846 / 180.0, 1e-15);
  // Dimensional conversion: e1/l = 5.5 / (157.98 - 5.5) (Table 11.1 flap hinge, radius).
  EXPECT_NEAR(s.c.blade.root_offset, 5.5 / (157.98 - 5.5), 1e-14);
  // Lag damper 1016 in-lbf-s/rad (section 11.1 item 2) over m0 Omega l^3.
  const double omega = 483.0 * 2.0 * 3.14159265358979323846 / 60.0, l = 157.98 - 5.5;
  const double m0 = 0.2011 / 386.08858;
  EXPECT_NEAR(s.blade.root.lag_hinge.damper, 1016.0 / (m0 * omega * l * l * l), 1e-12);
  // The mass was chosen for the Table 11.1 Lock number 4.919: check the choice, to 0.1%
  // (the mass is written with 4 digits).
  const double rho = 0.0023769 / (12.0 * 1728.0), a = 2.0 * 3.14159265358979323846, c = 6.75, R = 157.98;
  const double Ib = m0 * l * l * l / 3.0;
  EXPECT_NEAR(rho * a * c * R * R * R * R / Ib, 4.919, 0.001 * 4.919);
}

TEST(structure_rotors, TuningFailsClearlyWhenUnreachable) {
  // A hingeless torsion target below the propeller-moment floor sqrt((Im2 - Im3)/Im) ~ 1 /rev.
  Case c = load_case(case_path("soft_inplane.toml"));
  c.targets.torsion->per_rev = 0.5;
  try {
    apply_frequency_targets(c);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "blade.frequency_targets.torsion");
  }
}
