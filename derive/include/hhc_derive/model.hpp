// The report's model, derived: frames (Ch. II), kinematics (4.35-4.49), aerodynamic loads
// (4.7-4.34) and inertia loads (5.1-5.28). Each function cites the equations it implements.
#pragma once

#include <ginac/ginac.h>

#include <array>
#include <vector>

#include "hhc_derive/program.hpp"

namespace hhc::derive {

using Vec3 = std::array<GiNaC::ex, 3>;

// Eqns 2.1-2.7 exactly as printed. Convention: {b} = M {a} expresses the unit vectors of frame b in
// those of frame a; components of a vector then follow by projection, c_b = M c_a.
struct Frames {
  GiNaC::matrix T_nr;        // 2.1: {i j k} = T_nr {i_nr j_nr k_nr}
  GiNaC::matrix T_cone;      // 2.2: {e_x e_y e_z} = T_cone {i j k}
  GiNaC::matrix T_cone_inv;  // 2.3: {i j k} = T_cone_inv {e}
  GiNaC::matrix T_def;       // 2.4: {e'} = T_def {e}
  GiNaC::matrix T_def_inv;   // 2.5: {e} = T_def_inv {e'} (as printed: the transpose of 2.4)
  GiNaC::matrix T_tor;       // 2.6: {e''} = T_tor {e'}
  GiNaC::matrix T_und;       // 2.7: {e} = T_und {e''} (2.5 with phi = 0)
};
const Frames& frames();

Vec3 project(const GiNaC::matrix& M, const Vec3& c);  // c_b = M c_a
Vec3 row(const GiNaC::matrix& M, unsigned i);          // unit vector i of frame b in frame a
Vec3 cross(const Vec3& a, const Vec3& b);
Vec3 operator+(const Vec3& a, const Vec3& b);
Vec3 operator-(const Vec3& a, const Vec3& b);
Vec3 operator*(const GiNaC::ex& s, const Vec3& a);
Vec3 ddpsi(const Vec3& a);

// Kinematics (4.35-4.43): relative air velocity of the elastic axis U = V_EA - V_A, in the coned
// undeformed frame e and in the deformed frame e' (single primed, 4.43-4.45).
struct Kinematics {
  Vec3 R_EA_e;   // 4.36/4.38 in e components
  Vec3 V_EA_e;   // 4.35
  Vec3 V_A_e;    // 4.40
  Vec3 U_e;      // V_EA - V_A in e components
  Vec3 U1;       // single-primed components (4.43): U_x', U_y' (4.45), U_z' (4.44)
  Vec3 U1_d;     // d/dpsi (4.46, 4.47)
};
Kinematics kinematics();

// The kernels (one Program each), in the fixed order of generated/; after the implicit ones, for
// each of aero_unsteady, aero_quasisteady, aero_typical_section and inertia its ordered variants
// NAME_ordered and NAME_ordered_report (ordering.hpp, docs/ordering.md); then the restore kernels
// NAME_ordered_restore_GROUP of aero_unsteady, aero_quasisteady and inertia (docs/ordering.md 6.5).
std::vector<Program> all_programs();
Program aero_program(const std::string& name);  // aero_unsteady | aero_quasisteady | aero_typical_section
Program inertia_program();
Program kinematics_program();
// The elastic (structural) operator of Eqns 4.4-4.6 in weak form: the coefficients of the virtual
// curvatures, slopes and twists at one station (structure.cpp).
Program structural_program();

}  // namespace hhc::derive
