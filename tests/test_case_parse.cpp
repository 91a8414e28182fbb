// Case-file parsing: valid input, the dimensional conversion, and every kind of bad input
// (unknown key, wrong type, missing value, nonphysical number) named by key.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "hhc/case.hpp"
#include "hhc/structure/modes.hpp"

using namespace hhc;

namespace {

const char* kBase = R"(
title = "test"
[rotor]
blades = 4
lock_number = 5.5
solidity = 0.07
lift_curve_slope = 6.283185307179586
cd0 = 0.01
weight_coefficient = 0.005
fuselage_drag_area = 0.01
fuselage_offset = 0.3
[blade]
chord = 0.055
[blade.properties]
mass = 1.0
lag_stiffness = 0.03
flap_stiffness = 0.01
torsion_stiffness = 0.001
km2 = 0.0165
km3 = 0.002
[blade.root]
type = "hingeless"
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

// Parse must fail naming `key`; the message names the file too.
void expect_error(const std::string& text, const std::string& key, const std::string& fragment = "") {
  try {
    parse_case(text, "bad.toml");
    ADD_FAILURE() << "no error for key " << key;
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.toml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    if (!fragment.empty()) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
}

}  // namespace

TEST(case_parse, ValidNondimensionalCase) {
  const Case c = parse_case(kBase, "ok.toml");
  EXPECT_EQ(c.rotor.blades, 4);
  EXPECT_DOUBLE_EQ(c.rotor.lock_number, 5.5);
  EXPECT_DOUBLE_EQ(c.blade.properties.flap_stiffness.at(0.3), 0.01);
  EXPECT_EQ(c.blade.root.type, RootType::hingeless);
  EXPECT_FALSE(c.blade.root.pitch_spring.has_value());
  EXPECT_EQ(c.discretization.elements, 5);  // the report's default
  EXPECT_EQ(c.discretization.modes, 6);
}

TEST(case_parse, TabulatedDistributionInterpolates) {
  const Case c = parse_case(replace(kBase, "mass = 1.0", "mass = {x = [0.0, 0.5, 1.0], value = [2.0, 1.0, 0.5]}"), "ok.toml");
  EXPECT_DOUBLE_EQ(c.blade.properties.mass.at(0.25), 1.5);
  EXPECT_DOUBLE_EQ(c.blade.properties.mass.at(0.75), 0.75);
}

TEST(case_parse, DimensionalCaseConvertsToTheReportsUnits) {
  // A dimensional blade built from the nondimensional one: R = 200 in, e1 = 10 in (l = 190 in),
  // 300 rpm, m = 0.3 lb/in. Then EI/(m0 Omega^2 l^4) etc. must come back.
  const double g = 386.08858, pi = 3.14159265358979323846;
  const double l = 190.0, omega = 300.0 * 2.0 * pi / 60.0, m0 = 0.3 / g;
  const double S = m0 * omega * omega * l * l * l * l;
  const std::string text = std::string(R"(
units = "in-lbf-s"
[rotor]
blades = 4
lock_number = 5.0
solidity = 0.05
lift_curve_slope = 6.0
cd0 = 0.01
radius = 200.0
rpm = 300.0
gross_weight = 3000.0
flat_plate_area = 900.0
fuselage_offset = 50.0
[blade]
chord = 8.0
root_offset = 10.0
[blade.properties]
mass = 0.3
)") + "lag_stiffness = " + std::to_string(0.03 * S) + "\nflap_stiffness = " + std::to_string(0.01 * S) +
                           "\ntorsion_stiffness = " + std::to_string(0.001 * S) + R"(
km2 = 3.0
km3 = 0.4
[blade.root]
type = "articulated"
[blade.root.lag_hinge]
damper = 1000.0
)";
  const Case c = parse_case(text, "dim.toml");
  EXPECT_NEAR(c.blade.properties.lag_stiffness.at(0.5), 0.03, 1e-8);  // 1e-8: std::to_string keeps 6 decimals of ~1e7
  EXPECT_NEAR(c.blade.properties.flap_stiffness.at(0.5), 0.01, 1e-8);
  EXPECT_NEAR(c.blade.properties.mass.at(0.5), 1.0, 1e-15);
  EXPECT_NEAR(c.blade.properties.km2.at(0.5), 3.0 / l, 1e-15);
  EXPECT_NEAR(c.blade.root_offset, 10.0 / l, 1e-15);
  EXPECT_NEAR(c.blade.chord_over_R, 8.0 / 200.0, 1e-15);
  EXPECT_NEAR(c.blade.root.lag_hinge.damper, 1000.0 / (m0 * omega * l * l * l), 1e-15);
  const double rho = 0.0023769 / (12.0 * 1728.0);
  EXPECT_NEAR(c.rotor.weight_coefficient, 3000.0 / (rho * pi * 200.0 * 200.0 * std::pow(omega * 200.0, 2)), 1e-15);
  EXPECT_NEAR(c.rotor.fuselage_drag_area, 900.0 / (pi * 200.0 * 200.0), 1e-15);
  EXPECT_NEAR(c.rotor.fuselage_offset, 0.25, 1e-15);
}

TEST(case_parse, FrequencyTargetsReplaceStiffnesses) {
  std::string t = replace(kBase, "lag_stiffness = 0.03\n", "");
  t = replace(t, "[blade.properties]", "[blade.frequency_targets]\nlag = 0.735\n[blade.properties]");
  const Case c = parse_case(t, "ok.toml");
  ASSERT_TRUE(c.targets.lag.has_value());
  const Blade b = structure::apply_frequency_targets(c);
  EXPECT_NEAR(structure::uncoupled_fundamental(b, 5, structure::Motion::lag), 0.735, 1e-9);  // bisection to 1e-14
  // Both a stiffness and a target: ambiguous.
  expect_error(replace(kBase, "[blade.properties]", "[blade.frequency_targets]\nlag = 0.735\n[blade.properties]"),
               "blade.properties.lag_stiffness", "one or the other");
}

TEST(case_parse, UnknownKeys) {
  expect_error(replace(kBase, "blades = 4", "blades = 4\nblade_count = 4"), "rotor.blade_count", "unknown key");
  expect_error(replace(kBase, "km3 = 0.002", "km3 = 0.002\nmass_offset = 0.0"), "blade.properties.mass_offset", "unknown key");
  expect_error(std::string(kBase) + "[solver]\nx = 1\n", "solver", "unknown key");
}

TEST(case_parse, WrongTypes) {
  expect_error(replace(kBase, "blades = 4", "blades = \"four\""), "rotor.blades", "integer");
  expect_error(replace(kBase, "blades = 4", "blades = 4.5"), "rotor.blades", "integer");
  expect_error(replace(kBase, "lock_number = 5.5", "lock_number = \"5.5\""), "rotor.lock_number", "number");
  expect_error(replace(kBase, "type = \"hingeless\"", "type = 1"), "blade.root.type", "string");
  expect_error(replace(kBase, "mass = 1.0", "mass = [1.0, 2.0]"), "blade.properties.mass", "table");
}

TEST(case_parse, MissingValues) {
  expect_error(replace(kBase, "lock_number = 5.5\n", ""), "rotor.lock_number", "missing");
  expect_error(replace(kBase, "flap_stiffness = 0.01\n", ""), "blade.properties.flap_stiffness", "missing");
  expect_error(replace(kBase, "type = \"hingeless\"", ""), "blade.root.type", "hingeless");
  expect_error(replace(kBase, "mass = 1.0", "mass = {x = [0.0, 1.0]}"), "blade.properties.mass", "'value'");
}

TEST(case_parse, NonphysicalNumbers) {
  expect_error(replace(kBase, "flap_stiffness = 0.01", "flap_stiffness = -0.01"), "blade.properties.flap_stiffness", "> 0");
  expect_error(replace(kBase, "torsion_stiffness = 0.001", "torsion_stiffness = 0.0"), "blade.properties.torsion_stiffness", "> 0");
  expect_error(replace(kBase, "mass = 1.0", "mass = -1.0"), "blade.properties.mass", "> 0");
  expect_error(replace(kBase, "mass = 1.0", "mass = {x = [0.0, 1.0], value = [1.0, -0.1]}"), "blade.properties.mass", "> 0");
  // The chord is 0.055 l; with the elastic axis at the quarter chord the center of mass must lie
  // within [-0.75 c, 0.25 c] of it.
  expect_error(replace(kBase, "km3 = 0.002", "km3 = 0.002\ncg_offset = 0.02"), "blade.properties.cg_offset", "inside the chord");
  expect_error(replace(kBase, "km3 = 0.002", "km3 = 0.002\nac_offset = -0.05"), "blade.properties.ac_offset", "inside the chord");
  expect_error(std::string(kBase) + "[discretization]\nelements = 1\n", "discretization.elements", "[2, 200]");
  expect_error(std::string(kBase) + "[discretization]\nmodes = 0\n", "discretization.modes");
  expect_error(replace(kBase, "blades = 4", "blades = 0"), "rotor.blades");
  expect_error(replace(kBase, "km2 = 0.0165", "km2 = -0.01"), "blade.properties.km2", ">= 0");
  expect_error(replace(replace(kBase, "km2 = 0.0165", "km2 = 0.0"), "km3 = 0.002", "km3 = 0.0"), "blade.properties.km2", "polar");
  expect_error(replace(kBase, "chord = 0.055", "chord = 0.055\nroot_offset = -0.05"), "blade.root_offset", ">= 0");
  expect_error(replace(kBase, "type = \"hingeless\"", "type = \"gimballed\""), "blade.root.type");
  expect_error(replace(kBase, "type = \"hingeless\"", "type = \"articulated\"\n[blade.root.lag_hinge]\nspring = -1.0"),
               "blade.root.lag_hinge.spring", ">= 0");
  expect_error(replace(kBase, "type = \"hingeless\"", "type = \"hingeless\"\n[blade.root.lag_hinge]\ndamper = 0.02"),
               "blade.root.lag_hinge", "hingeless");
  expect_error(replace(kBase, "mass = 1.0", "mass = {x = [0.0, 0.8], value = [1.0, 1.0]}"), "blade.properties.mass.x", "last 1");
}

TEST(case_parse, SyntaxErrorNamesTheFile) {
  try {
    parse_case("[rotor\nblades = 4", "broken.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.toml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("syntax"), std::string::npos);
  }
}

TEST(case_parse, MissingFile) {
  EXPECT_THROW(load_case("/nonexistent/case.toml"), InputError);
}

// [blade.damping] modes: ratios of critical damping per rotating mode, each in [0, 1], an array.
TEST(case_parse, ModalDampingRatios) {
  const std::string base = replace(kBase, "[blade.root]", "[blade.damping]\nmodes = [0.0, 0.02, 0.5]\n[blade.root]");
  const Case c = parse_case(base, "ok.toml");
  EXPECT_EQ(c.blade.modal_damping_ratio, (std::vector<double>{0.0, 0.02, 0.5}));
  EXPECT_TRUE(parse_case(kBase, "ok.toml").blade.modal_damping_ratio.empty());
  expect_error(replace(base, "0.5]", "1.5]"), "blade.damping.modes", "in [0, 1] (got 1.5)");
  expect_error(replace(base, "[0.0,", "[-0.01,"), "blade.damping.modes", "in [0, 1]");
  expect_error(replace(base, "[0.0, 0.02, 0.5]", "0.02"), "blade.damping.modes", "an array of numbers");
  expect_error(replace(base, "[0.0, 0.02, 0.5]", "[0.0, \"x\"]"), "blade.damping.modes");
}
