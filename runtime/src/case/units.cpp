#include "units.hpp"

#include <fmt/format.h>

#include <cmath>

#include "hhc/constants.hpp"

namespace hhc::detail {

namespace {
// Mean of a piecewise-linear distribution over [0, 1] (trapezoidal rule is exact for it).
double mean(const Distribution& d) {
  if (d.is_uniform()) return d.value[0];
  double s = 0.0;
  for (std::size_t i = 1; i < d.x.size(); ++i) s += 0.5 * (d.value[i] + d.value[i - 1]) * (d.x[i] - d.x[i - 1]);
  return s;
}
}  // namespace

void nondimensionalize(Case& c, const DimensionalInput& d) {
  const double R = d.radius_in;
  const double e1 = d.root_offset_in;
  const double l = R - e1;  // elastic length: the blade runs from the root offset to the tip
  const double omega = d.rpm * 2.0 * kPi / 60.0;
  BladeProperties& p = c.blade.properties;
  // mass: lb/in -> lbf s^2/in^2 (slinch per inch)
  p.mass.scale(1.0 / kGravityInPerS2);
  const double m0 = d.reference_mass_lb_per_in ? *d.reference_mass_lb_per_in / kGravityInPerS2 : mean(p.mass);
  p.mass.scale(1.0 / m0);
  const double stiff = m0 * omega * omega * l * l * l * l;
  p.lag_stiffness.scale(1.0 / stiff);
  p.flap_stiffness.scale(1.0 / stiff);
  p.torsion_stiffness.scale(1.0 / stiff);
  p.km2.scale(1.0 / l);
  p.km3.scale(1.0 / l);
  p.cg_offset.scale(1.0 / l);
  p.ac_offset.scale(1.0 / l);
  const double spring = m0 * omega * omega * l * l * l;
  const double damper = m0 * omega * l * l * l;
  RootCondition& root = c.blade.root;
  root.flap_hinge.spring /= spring;
  root.flap_hinge.damper /= damper;
  root.lag_hinge.spring /= spring;
  root.lag_hinge.damper /= damper;
  if (root.pitch_spring) *root.pitch_spring /= spring;
  root.pitch_damper /= damper;
  c.blade.root_offset = e1 / l;
  c.blade.chord_over_R = d.chord_in / R;
  const double disk = kPi * R * R;
  const double tip_speed = omega * R;
  c.rotor.weight_coefficient = d.gross_weight_lbf / (d.air_density_lbf_s2_per_in4 * disk * tip_speed * tip_speed);
  c.rotor.fuselage_drag_area = d.flat_plate_area_in2 / disk;
  c.rotor.fuselage_offset = d.fuselage_offset_in / R;
  c.scales = ReferenceScales{true, R, l, m0, omega};
  c.notes.push_back(fmt::format(
      "dimensional case: R = {:.4g} in, l = {:.4g} in, Omega = {:.5g} rad/s, m0 = {:.5g} lbf s^2/in^2, "
      "e1/l = {:.5g}, c/R = {:.5g}, C_W = {:.5g}, f/A = {:.5g}",
      R, l, omega, m0, c.blade.root_offset, c.blade.chord_over_R, c.rotor.weight_coefficient,
      c.rotor.fuselage_drag_area));
  // Lock number implied by the blade mass (gamma = rho a c R^4 / I_b, I_b about the hinge).
  double Ib = 0.0;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    const double x = (i + 0.5) / n;
    Ib += p.mass.at(x) * m0 * (x * l) * (x * l) * (l / n);
  }
  const double gamma = d.air_density_lbf_s2_per_in4 * c.rotor.lift_curve_slope * d.chord_in * R * R * R * R / Ib;
  c.notes.push_back(fmt::format("Lock number implied by the blade mass about the root offset: {:.4f} (given {:.4f})",
                                gamma, c.rotor.lock_number));
}

}  // namespace hhc::detail
