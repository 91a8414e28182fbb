#include "hhc/structure/model.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

namespace hhc::structure {

const char* to_string(Motion m) {
  switch (m) {
    case Motion::lag: return "lag";
    case Motion::flap: return "flap";
    case Motion::torsion: return "torsion";
  }
  return "?";
}

Motion motion_of(DofKind k) {
  switch (k) {
    case DofKind::v:
    case DofKind::v_x: return Motion::lag;
    case DofKind::w:
    case DofKind::w_x: return Motion::flap;
    case DofKind::phi: return Motion::torsion;
  }
  return Motion::torsion;
}

FiniteElementModel::FiniteElementModel(const Blade& blade, int elements, double collective, ModelOptions options)
    : blade_(blade), elements_(elements), collective_(collective), options_(options) {
  if (elements < 1) throw std::invalid_argument("FiniteElementModel: at least one element");
  const int n = total_dofs();
  M_ = Eigen::MatrixXd::Zero(n, n);
  K_ = Eigen::MatrixXd::Zero(n, n);
  C_ = Eigen::MatrixXd::Zero(n, n);
  if (options_.gauss_points < 1 || options_.gauss_points > 8)
    throw std::invalid_argument("FiniteElementModel: gauss_points in [1, 8]");
  double gx[8], gw[8];
  gauss_legendre01(options_.gauss_points, gx, gw);
  const double h = element_length();
  for (int e = 0; e < elements_; ++e) {
    ElementMatrices em;
    for (int g = 0; g < options_.gauss_points; ++g) {
      const double x0 = node_x(e) + gx[g] * h;
      add_section(shape_rows(gx[g], h), section(x0), gw[g] * h, em);
    }
    const auto dofs = element_dofs(e);
    for (int i = 0; i < kElementDofs; ++i) {
      for (int j = 0; j < kElementDofs; ++j) {
        M_(dofs[i], dofs[j]) += em.mass(i, j);
        K_(dofs[i], dofs[j]) += em.stiffness(i, j);
        C_(dofs[i], dofs[j]) += em.damping(i, j);
      }
    }
  }
  // Root conditions (node 0: dofs 0..4 = v, v_x, w, w_x, phi).
  const RootCondition& root = blade_.root;
  std::set<int> fixed = {0, 2};  // v = w = 0 at the root (offset) for both root types
  if (root.type == RootType::hingeless) {
    fixed.insert(1);
    fixed.insert(3);
  } else {
    K_(1, 1) += root.lag_hinge.spring;
    C_(1, 1) += root.lag_hinge.damper;
    K_(3, 3) += root.flap_hinge.spring;
    C_(3, 3) += root.flap_hinge.damper;
  }
  if (root.pitch_spring) {
    K_(4, 4) += *root.pitch_spring;
    C_(4, 4) += root.pitch_damper;
  } else {
    fixed.insert(4);
  }
  for (int i = 0; i < n; ++i) {
    if (fixed.count(i) == 0) free_.push_back(i);
  }
}

std::array<int, kElementDofs> FiniteElementModel::element_dofs(int e) const {
  const int a = 5 * e, b = 5 * (e + 1), mid = 5 * (elements_ + 1) + e;
  return {a, a + 1, b, b + 1, a + 2, a + 3, b + 2, b + 3, a + 4, mid, b + 4};
}

DofKind FiniteElementModel::kind(int d) const {
  if (d >= 5 * (elements_ + 1)) return DofKind::phi;
  switch (d % 5) {
    case 0: return DofKind::v;
    case 1: return DofKind::v_x;
    case 2: return DofKind::w;
    case 3: return DofKind::w_x;
    default: return DofKind::phi;
  }
}

Eigen::MatrixXd FiniteElementModel::reduce(const Eigen::MatrixXd& A) const {
  const int n = static_cast<int>(free_.size());
  Eigen::MatrixXd R(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) R(i, j) = A(free_[i], free_[j]);
  return R;
}

double FiniteElementModel::tension(double x0) const {
  // The integrand m(s) (s + e1) is piecewise quadratic: split at the mass breakpoints and use
  // 3-point Gauss per piece (exact).
  std::vector<double> cuts = {x0, 1.0};
  for (double b : blade_.properties.mass.x) {
    if (b > x0 && b < 1.0) cuts.push_back(b);
  }
  std::sort(cuts.begin(), cuts.end());
  double gx[3], gw[3];
  gauss_legendre01(3, gx, gw);
  double T = 0.0;
  for (std::size_t k = 1; k < cuts.size(); ++k) {
    const double a = cuts[k - 1], len = cuts[k] - a;
    for (int g = 0; g < 3; ++g) {
      const double s = a + gx[g] * len;
      T += gw[g] * len * blade_.properties.mass.at(s) * (s + blade_.root_offset);
    }
  }
  return T;
}

Section FiniteElementModel::section(double x0) const {
  const BladeProperties& p = blade_.properties;
  Section s;
  s.m = p.mass.at(x0);
  s.EI_lag = p.lag_stiffness.at(x0);
  s.EI_flap = p.flap_stiffness.at(x0);
  s.GJ = p.torsion_stiffness.at(x0);
  const double k2 = p.km2.at(x0), k3 = p.km3.at(x0);
  s.Im2 = s.m * k2 * k2;
  s.Im3 = s.m * k3 * k3;
  s.radius = x0 + blade_.root_offset;
  s.tension = tension(x0);
  if (!options_.uncoupled) {
    s.x_I = p.cg_offset.at(x0);
    s.theta = collective_ + blade_.twist * x0;  // Eqn 4.1 at constant root pitch (section 3.1)
  }
  s.q_lag = blade_.damping_lag;
  s.q_flap = blade_.damping_flap;
  s.q_torsion = blade_.damping_torsion;
  return s;
}

}  // namespace hhc::structure
