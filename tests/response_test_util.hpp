// Helpers for the response tests: build a blade model from inline case text.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/response/model.hpp"
#include "hhc/response/periodic.hpp"
#include "hhc/structure/modes.hpp"

namespace hhc::test_util {

// A tuned rotor (analysis::RotorAnalysis) and its modes at one collective.
struct Setup {
  std::shared_ptr<const analysis::RotorAnalysis> rotor;
  Case c;       // the case with the tuned blade (rotor->rotor_case())
  Blade blade;  // the tuned blade
  double collective = 0.0;
  int n_modes = 0;
  structure::ModeSet modes;
  std::vector<std::string> labels;
  // A blade model with `mo` on these modes.
  response::ModalModel model(const response::ModelOptions& mo) const {
    return rotor->model(collective, mo, c.discretization.elements, n_modes);
  }
};

inline Setup setup_from_case(Case c, double collective = 0.0, int n_modes = -1) {
  auto rotor = std::make_shared<const analysis::RotorAnalysis>(std::move(c));
  const Case& tc = rotor->rotor_case();
  const int nm = n_modes > 0 ? n_modes : tc.discretization.modes;
  const auto ms = rotor->modes(collective, tc.discretization.elements, nm);
  return Setup{rotor, tc, tc.blade, collective, nm, *ms, response::mode_labels(*ms)};
}

inline Setup setup_from_text(const std::string& toml, double collective = 0.0, int n_modes = -1) {
  return setup_from_case(parse_case(toml, "<test case>"), collective, n_modes);
}

inline Setup setup_from_file(const std::string& path, double collective = 0.0, int n_modes = -1) {
  return setup_from_case(load_case(path), collective, n_modes);
}

// A rigid flapping blade: articulated, no offset, uniform; lag restrained by a stiff hinge spring and
// torsion by a stiff control system, flap stiffness high so that elastic flap modes are far away;
// no flapwise section inertia (k_m3 = 0): the theory's rigid blade has no rotary inertia of the slope.
inline std::string rigid_flap_case(double lock = 8.0) {
  return R"(
title = "rigid flapping blade"
[rotor]
blades = 4
lock_number = )" + std::to_string(lock) + R"(
solidity = 0.07
lift_curve_slope = 6.283185307179586
cd0 = 0.0
weight_coefficient = 0.005
fuselage_drag_area = 0.01
fuselage_offset = 0.3
[blade]
chord = 0.055
root_offset = 0.0
[blade.properties]
mass = 1.0
lag_stiffness = 50.0
flap_stiffness = 50.0
torsion_stiffness = 5.0
km2 = 0.0165
km3 = 0.0
cg_offset = 0.0
ac_offset = 0.0
[blade.root]
type = "articulated"
[blade.root.flap_hinge]
spring = 0.0
[blade.root.lag_hinge]
spring = 400.0
[blade.root.pitch]
spring = 400.0
[discretization]
elements = 4
modes = 3
harmonics = 5
)";
}

}  // namespace hhc::test_util
