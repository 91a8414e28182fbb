// The 11-degree-of-freedom beam element of section 3.1 and its linear matrices (Eqn 3.1).
// Local ordering: [v1, v1_x, v2, v2_x, w1, w1_x, w2, w2_x, phi1, phi_mid, phi2]
// (cubic Hermite lag v and flap w, quadratic Lagrange torsion phi with a mid-element node).
// The matrices come from the linear homogeneous part of Eqns 4.3-4.6; docs/structure.md derives them.
#pragma once

#include <Eigen/Dense>

namespace hhc::structure {

inline constexpr int kElementDofs = 11;
using ElementVector = Eigen::Matrix<double, 1, kElementDofs>;
using ElementMatrix = Eigen::Matrix<double, kElementDofs, kElementDofs>;

// Shape-function rows: field(xi) = row * element_dofs. xi in [0, 1], h the element length.
struct ShapeRows {
  ElementVector v, v_x, v_xx, w, w_x, w_xx, phi, phi_x;
};
ShapeRows shape_rows(double xi, double h);

// Section data at one spanwise station (nondimensional, section 4.3.3).
struct Section {
  double m = 0.0;        // mass per length
  double EI_lag = 0.0;   // E I2 (chordwise bending)
  double EI_flap = 0.0;  // E I3 (flapwise bending)
  double GJ = 0.0;
  double Im2 = 0.0;      // m km2^2
  double Im3 = 0.0;      // m km3^2
  double x_I = 0.0;      // center of mass ahead of the elastic axis
  double radius = 0.0;   // x0 + e1, distance from the rotation axis
  double tension = 0.0;  // centrifugal tension T (Eqn 4.3 with p_XI = m (x0 + e1))
  double theta = 0.0;    // theta_G = theta_0 + theta_b(x0): principal-axis rotation
  double q_lag = 0.0, q_flap = 0.0, q_torsion = 0.0;  // viscous structural damping
};

struct ElementMatrices {
  ElementMatrix mass = ElementMatrix::Zero();       // [I_1^e]
  ElementMatrix stiffness = ElementMatrix::Zero();  // [B_1^e] + [K_1^e] + [T_1^e]
  ElementMatrix damping = ElementMatrix::Zero();    // structural damping
};

// Integrand of the element matrices at one station (weight not applied).
void add_section(const ShapeRows& s, const Section& p, double weight, ElementMatrices& out);

// Gauss-Legendre points and weights on [0, 1], any n >= 1 (Newton on the Legendre polynomial P_n):
// the one rule of the runtime (element matrices, blade stations, the span rule of the hub loads).
void gauss_legendre01(int n, double* xi, double* w);

}  // namespace hhc::structure
