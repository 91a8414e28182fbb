#include "hhc/structure/element.hpp"

#include <cmath>
#include <stdexcept>

#include "hhc/constants.hpp"

namespace hhc::structure {

ShapeRows shape_rows(double xi, double h) {
  ShapeRows s;
  s.v.setZero();
  s.v_x.setZero();
  s.v_xx.setZero();
  s.w.setZero();
  s.w_x.setZero();
  s.w_xx.setZero();
  s.phi.setZero();
  s.phi_x.setZero();
  const double x2 = xi * xi, x3 = x2 * xi;
  // Cubic Hermite polynomials for (u1, u1_x, u2, u2_x).
  const double H[4] = {1.0 - 3.0 * x2 + 2.0 * x3, h * (xi - 2.0 * x2 + x3), 3.0 * x2 - 2.0 * x3, h * (x3 - x2)};
  const double Hx[4] = {(-6.0 * xi + 6.0 * x2) / h, 1.0 - 4.0 * xi + 3.0 * x2, (6.0 * xi - 6.0 * x2) / h, 3.0 * x2 - 2.0 * xi};
  const double Hxx[4] = {(-6.0 + 12.0 * xi) / (h * h), (-4.0 + 6.0 * xi) / h, (6.0 - 12.0 * xi) / (h * h), (6.0 * xi - 2.0) / h};
  for (int i = 0; i < 4; ++i) {
    s.v(i) = H[i];
    s.v_x(i) = Hx[i];
    s.v_xx(i) = Hxx[i];
    s.w(4 + i) = H[i];
    s.w_x(4 + i) = Hx[i];
    s.w_xx(4 + i) = Hxx[i];
  }
  // Quadratic Lagrange polynomials for (phi1, phi_mid, phi2) at xi = 0, 1/2, 1.
  s.phi(8) = (1.0 - xi) * (1.0 - 2.0 * xi);
  s.phi(9) = 4.0 * xi * (1.0 - xi);
  s.phi(10) = xi * (2.0 * xi - 1.0);
  s.phi_x(8) = (4.0 * xi - 3.0) / h;
  s.phi_x(9) = (4.0 - 8.0 * xi) / h;
  s.phi_x(10) = (4.0 * xi - 1.0) / h;
  return s;
}

void add_section(const ShapeRows& s, const Section& p, double wt, ElementMatrices& out) {
  const double c = std::cos(p.theta), sn = std::sin(p.theta);
  // Bending: principal axes rotated by theta_G (Eqns 4.4, 4.5, linear part).
  const double Dvv = p.EI_lag * c * c + p.EI_flap * sn * sn;
  const double Dww = p.EI_lag * sn * sn + p.EI_flap * c * c;
  const double Dvw = (p.EI_lag - p.EI_flap) * sn * c;
  auto sym = [](const ElementVector& a, const ElementVector& b) -> ElementMatrix {
    return a.transpose() * b + b.transpose() * a;
  };
  ElementMatrix K = Dvv * s.v_xx.transpose() * s.v_xx + Dww * s.w_xx.transpose() * s.w_xx + Dvw * sym(s.v_xx, s.w_xx);
  // Torsion (Eqn 4.6): (G J phi_x)_x and the propeller moment (I_m2 - I_m3) cos 2 theta_G phi.
  K += p.GJ * s.phi_x.transpose() * s.phi_x + (p.Im2 - p.Im3) * std::cos(2.0 * p.theta) * s.phi.transpose() * s.phi;
  // Centrifugal tension -(T v_x)_x, -(T w_x)_x, and the in-plane centrifugal softening -m v (Eqn 4.4).
  K += p.tension * (s.v_x.transpose() * s.v_x + s.w_x.transpose() * s.w_x) - p.m * s.v.transpose() * s.v;
  // Mass-offset couplings (Eqns 4.4-4.6, linear in v, w, phi, symmetric by Hamilton's principle).
  K += p.m * p.x_I * sn * sym(s.v, s.phi);
  K += p.m * p.x_I * p.radius * (c * sym(s.w_x, s.phi) - sn * sym(s.v_x, s.phi));
  ElementMatrix M = p.m * (s.v.transpose() * s.v + s.w.transpose() * s.w) +
                    (p.Im2 + p.Im3) * s.phi.transpose() * s.phi +
                    p.m * p.x_I * (c * sym(s.w, s.phi) - sn * sym(s.v, s.phi));
  ElementMatrix C = p.q_lag * s.v.transpose() * s.v + p.q_flap * s.w.transpose() * s.w +
                    p.q_torsion * s.phi.transpose() * s.phi;
  out.stiffness += wt * K;
  out.mass += wt * M;
  out.damping += wt * C;
}

void gauss_legendre01(int n, double* xi, double* w) {
  // Abscissae and weights on [-1, 1] by Newton iteration on P_n (Golub-Welsch not needed at these sizes).
  if (n < 1) throw std::invalid_argument("gauss_legendre01: n >= 1");
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    xi[i] = 0.5 * (1.0 - z);
    w[i] = 1.0 / ((1.0 - z * z) * dp * dp);  // (2 / ((1-z^2) P'^2)) / 2
  }
}

}  // namespace hhc::structure
