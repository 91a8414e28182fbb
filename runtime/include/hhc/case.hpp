// Case files: the rotor and blade description read from TOML (docs/cases.md describes the format).
// Everything here is nondimensional in the report's scheme (section 4.3.3 and the nomenclature):
// lengths by l (elastic blade length), mass per length by m0, time by 1/Omega,
// bending/torsion stiffness by m0 Omega^2 l^4, hinge springs by m0 Omega^2 l^3, hinge dampers by
// m0 Omega l^3. A dimensional file is converted once, in case/units.cpp.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hhc {

// Bad input: exit code 2 in hhcsim. The message names the file, the key and what was expected.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& key, const std::string& expectation);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  std::string key_;
};

// A spanwise property: constant, or piecewise linear in x0/l over [0, 1].
struct Distribution {
  std::vector<double> x;      // stations x0/l, strictly increasing, first 0, last 1 (size 1: uniform)
  std::vector<double> value;  // values at the stations
  static Distribution uniform(double v) { return Distribution{{0.0}, {v}}; }
  double at(double x0) const;
  double min_value() const;
  bool is_uniform() const { return x.size() == 1; }
  void scale(double s);
};

struct BladeProperties {
  Distribution mass;              // m/m0
  Distribution lag_stiffness;     // E I2 / (m0 Omega^2 l^4)   (chordwise; Eqn 4.4 at theta_G = 0)
  Distribution flap_stiffness;    // E I3 / (m0 Omega^2 l^4)   (flapwise; Eqn 4.5 at theta_G = 0)
  Distribution torsion_stiffness; // G J / (m0 Omega^2 l^4)
  Distribution km2;               // radius of gyration of I_m2 (chordwise mass distribution) / l
  Distribution km3;               // radius of gyration of I_m3 (thickness-wise) / l
  Distribution cg_offset;         // x_I / l, center of mass ahead of the elastic axis
  Distribution ac_offset;         // x_A / l, aerodynamic center ahead of the elastic axis
};

enum class RootType { hingeless, articulated };

struct HingeRestraint {
  double spring = 0.0;  // K / (m0 Omega^2 l^3)
  double damper = 0.0;  // C / (m0 Omega l^3)
};

struct RootCondition {
  RootType type = RootType::hingeless;
  HingeRestraint flap_hinge;  // articulated only
  HingeRestraint lag_hinge;   // articulated only
  // Control-system torsional stiffness at the pitch bearing, K/(m0 Omega^2 l^3);
  // empty = rigid control system (phi = 0 at the root).
  std::optional<double> pitch_spring;
  double pitch_damper = 0.0;
};

// Which parameter a frequency target adjusts.
enum class TuneBy { stiffness, hinge_spring, pitch_spring };

struct FrequencyTarget {
  double per_rev = 0.0;  // uncoupled rotating fundamental, /rev
  TuneBy by = TuneBy::stiffness;
};

struct FrequencyTargets {
  std::optional<FrequencyTarget> lag, flap, torsion;
  // Root offset e1/l of the blade the targets refer to (default: the blade's own). Section 10.1
  // keeps the soft-in-plane stiffnesses (tuned at e1 = 0) and then adds a 5% offset.
  std::optional<double> tuned_at_root_offset;
  // Root type of the blade the targets refer to (default: the blade's own); section 10.1's
  // articulated blade keeps the hingeless soft-in-plane stiffnesses.
  std::optional<RootType> tuned_with_root_type;
  // false: targets are uncoupled fundamentals (sections 7.1, 10.1); true: the lowest coupled
  // mode dominated by that motion at the case's collective (Table 11.2 lists coupled modes).
  bool coupled = false;
};

struct Rotor {
  int blades = 4;
  double lock_number = 0.0;
  double solidity = 0.0;
  double lift_curve_slope = 0.0;
  double cd0 = 0.0;
  double weight_coefficient = 0.0;  // C_W
  double fuselage_drag_area = 0.0;  // f / (pi R^2)
  double fuselage_offset = 0.0;     // h / R
};

struct Blade {
  double root_offset = 0.0;           // e1 / l
  double chord_over_R = 0.0;          // c / R
  double elastic_axis_chord_fraction = 0.25;  // elastic axis aft of the leading edge, fraction of chord
  double precone = 0.0;               // beta_p, rad
  double twist = 0.0;                 // built-in linear twist theta_b(x0) = twist * x0, rad (tip minus root)
  BladeProperties properties;
  double damping_lag = 0.0;           // q_SL / (m0 Omega)
  double damping_flap = 0.0;          // q_SF / (m0 Omega)
  double damping_torsion = 0.0;       // q_ST / (m0 Omega l^2)
  // Viscous damping ratio zeta_i of the i-th rotating coupled mode (modal damping 2 zeta_i omega_i
  // M_i added to the modal equations); modes beyond the list have none.
  std::vector<double> modal_damping_ratio;
  RootCondition root;
};

struct Discretization {
  int elements = 5;   // the report's five elements (section 3.1, Ref. 8)
  int modes = 6;
  int harmonics = 5;
};

// Reference scales of a dimensional case (for reporting; all model data are nondimensional).
struct ReferenceScales {
  bool dimensional = false;
  double radius_in = 0.0;
  double elastic_length_in = 0.0;
  double m0_lbf_s2_per_in2 = 0.0;  // reference mass per length (slinch / in)
  double omega_rad_s = 0.0;
};

struct Case {
  std::string file;   // path the case was read from (for messages)
  std::string title;
  Rotor rotor;
  Blade blade;
  FrequencyTargets targets;
  Discretization discretization;
  double collective = 0.0;  // root collective pitch theta_0 at which the modes are computed, rad
  ReferenceScales scales;
  std::vector<std::string> notes;  // conversions and derived quantities, for the log
};

// Parse a case file. Throws InputError (file, key, expectation) for any bad input.
Case load_case(const std::string& path);
// Parse case text; `file` is used in messages only.
Case parse_case(const std::string& text, const std::string& file);

}  // namespace hhc
