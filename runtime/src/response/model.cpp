#include "hhc/response/model.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "generated/interface.hpp"
#include "hhc/structure/element.hpp"

namespace hhc::response {

namespace hk = hhc::kernels;

const char* to_string(AeroModel a) {
  switch (a) {
    case AeroModel::quasisteady: return "quasisteady";
    case AeroModel::unsteady: return "unsteady";
    case AeroModel::typical_section: return "typical-section";
  }
  return "?";
}
const char* to_string(LoadsVariant l) {
  switch (l) {
    case LoadsVariant::implicit: return "implicit";
    case LoadsVariant::ordered: return "ordered";
    case LoadsVariant::ordered_report: return "ordered-report";
  }
  return "?";
}

namespace {
struct RestoreName {
  const char* name;
  InertiaRestore inertia;
  AeroRestore aero;
};
// The ordered+GROUP formulations (docs/ordering.md 6.5).
const std::vector<RestoreName>& restore_table() {
  static const std::vector<RestoreName> t = {
      {"foreshortening", InertiaRestore::foreshortening, AeroRestore::none},
      {"cg", InertiaRestore::cg, AeroRestore::none},
      {"section-inertia", InertiaRestore::section_inertia, AeroRestore::none},
      {"pitch-trig", InertiaRestore::pitch_trig, AeroRestore::none},
      {"inertia-all", InertiaRestore::all, AeroRestore::none},
      {"inertia-other", InertiaRestore::other, AeroRestore::none},
      {"drag", InertiaRestore::none, AeroRestore::drag},
      {"apparent-mass", InertiaRestore::none, AeroRestore::apparent_mass},
      {"incidence-trig", InertiaRestore::none, AeroRestore::incidence_trig},
      {"torsion-trig", InertiaRestore::none, AeroRestore::torsion_trig},
      {"aero-all", InertiaRestore::none, AeroRestore::all},
      {"aero-other", InertiaRestore::none, AeroRestore::other},
      {"all", InertiaRestore::all, AeroRestore::all},
  };
  return t;
}
}  // namespace

std::vector<std::string> formulation_names() {
  std::vector<std::string> n = {"implicit",        "ordered",          "ordered-report",
                                "aero-ordered",    "aero-ordered-report", "inertia-ordered",
                                "inertia-ordered-report"};
  for (const auto& [g, i, a] : restore_table()) n.push_back(std::string("ordered+") + g);
  return n;
}

void apply_formulation(const std::string& name, ModelOptions& mo) {
  mo.aero_loads.reset();
  mo.inertia_loads.reset();
  mo.inertia_restore = InertiaRestore::none;
  mo.aero_restore = AeroRestore::none;
  for (const auto& r : restore_table())
    if (name == std::string("ordered+") + r.name) {
      mo.loads = LoadsVariant::ordered;
      mo.inertia_restore = r.inertia;
      mo.aero_restore = r.aero;
      return;
    }
  if (name == "implicit") mo.loads = LoadsVariant::implicit;
  else if (name == "ordered") mo.loads = LoadsVariant::ordered;
  else if (name == "ordered-report") mo.loads = LoadsVariant::ordered_report;
  else if (name == "aero-ordered" || name == "aero-ordered-report") {
    mo.loads = LoadsVariant::implicit;
    mo.aero_loads = name == "aero-ordered" ? LoadsVariant::ordered : LoadsVariant::ordered_report;
  } else if (name == "inertia-ordered" || name == "inertia-ordered-report") {
    mo.loads = LoadsVariant::implicit;
    mo.inertia_loads = name == "inertia-ordered" ? LoadsVariant::ordered : LoadsVariant::ordered_report;
  } else {
    std::string all;
    for (const auto& n : formulation_names()) all += (all.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown formulation '" + name + "' (expected one of: " + all + ")");
  }
}

control::PitchValue Controls::root_pitch(double psi) const {
  control::PitchValue p = control::evaluate(hhc, hhc_frequency, psi);
  if (!ibc.empty()) {
    const control::PitchValue b = control::evaluate(ibc, psi);
    p.theta += b.theta;
    p.dtheta += b.dtheta;
    p.ddtheta += b.ddtheta;
  }
  const double c = std::cos(psi), s = std::sin(psi);
  p.theta += theta0 + theta1c * c + theta1s * s;
  p.dtheta += -theta1c * s + theta1s * c;
  p.ddtheta += -theta1c * c - theta1s * s;
  return p;
}

namespace detail {

// A generated kernel bound to the station vector: its function, sizes, the station slot of each
// input and, per Jacobian column, its local index and pitch index (-1: none).
struct BoundKernel {
  hk::KernelFn fn = nullptr;
  int n_in = 0, n_out = 0, n_jac = 0;
  std::vector<int> slot_of_input, local_of_col, theta_of_col;
  int h_col = -1;  // Jacobian column of H (unsteady aerodynamics), -1 if the kernel does not take H
  int hts_col = -1, qts_col = -1;  // Jacobian columns of H_TS and Q_TS (typical section), -1 if absent
};

}  // namespace detail

namespace {

using hk::Symbol;

// The station vector holds every registry symbol (hk::Symbol, generated/interface.hpp), indexed by
// symbol; the kernels' inputs are gathered from it through their generated in_symbols.
constexpr int kSymbols = hk::symbol_count;
constexpr int slot(Symbol s) { return hk::index(s); }

// The locals: the symbols that depend on the generalized coordinates, in the order of the chain
// rule G * L of evaluate() (the modal Jacobians are sums over this order).
enum Local {
  L_v, L_w, L_phi, L_vx, L_wx, L_vd, L_wd, L_phid, L_vxd, L_wxd, L_vdd, L_wdd, L_phidd, L_vxdd, L_wxdd,
  L_u, L_ud, L_udd, L_vxx, L_wxx, L_phix, kLocals
};
constexpr Symbol kLocalSymbol[kLocals] = {
    Symbol::v,      Symbol::w,      Symbol::phi,   Symbol::v_x,    Symbol::w_x,   Symbol::v_d,     Symbol::w_d,
    Symbol::phi_d,  Symbol::v_x_d,  Symbol::w_x_d, Symbol::v_dd,   Symbol::w_dd,  Symbol::phi_dd,  Symbol::v_x_dd,
    Symbol::w_x_dd, Symbol::u,      Symbol::u_d,   Symbol::u_dd,   Symbol::v_xx,  Symbol::w_xx,    Symbol::phi_x};
constexpr int local_of(Symbol s) {
  for (int i = 0; i < kLocals; ++i)
    if (kLocalSymbol[i] == s) return i;
  return -1;
}
// The pitch inputs of ParameterJacobians::R_theta / Q_theta: theta_G, theta_G_d, theta_G_dd.
constexpr int theta_of(Symbol s) {
  return s == Symbol::theta_G ? 0 : s == Symbol::theta_G_d ? 1 : s == Symbol::theta_G_dd ? 2 : -1;
}

// Whether evaluate() fills the station slot of s. No default: a symbol added to the registry is a
// -Wswitch error here until the runtime says whether it provides it.
constexpr bool filled(Symbol s) {
  switch (s) {
    case Symbol::v: case Symbol::v_d: case Symbol::v_dd: case Symbol::w: case Symbol::w_d: case Symbol::w_dd:
    case Symbol::phi: case Symbol::phi_d: case Symbol::phi_dd: case Symbol::v_x: case Symbol::v_x_d:
    case Symbol::v_x_dd: case Symbol::w_x: case Symbol::w_x_d: case Symbol::w_x_dd: case Symbol::v_xx:
    case Symbol::w_xx: case Symbol::phi_x: case Symbol::u: case Symbol::u_d: case Symbol::u_dd:
    case Symbol::theta_G: case Symbol::theta_G_d: case Symbol::theta_G_dd: case Symbol::H: case Symbol::H_TS:
    case Symbol::Q_TS: case Symbol::psi: case Symbol::x0: case Symbol::e1: case Symbol::beta_p: case Symbol::mu:
    case Symbol::lambda: case Symbol::Rbar: case Symbol::bR: case Symbol::x_A: case Symbol::CD0_a:
    case Symbol::m: case Symbol::x_I: case Symbol::I_m2: case Symbol::I_m3: case Symbol::k_nc: case Symbol::s_rf:
    case Symbol::EI_lag: case Symbol::EI_flap: case Symbol::GJ:
      return true;
    case Symbol::v_xx_d: case Symbol::w_xx_d: case Symbol::phi_x_d:
      return false;  // no kernel takes them (the structural operator is not differentiated in psi)
  }
  return false;
}
// Jacobian columns the model uses: locals (chain rule), the pitch (parameter Jacobians) and the
// aerodynamic states (H through h_col; H_TS, Q_TS are held by the typical-section iteration).
constexpr bool chained(Symbol s) {
  return local_of(s) >= 0 || theta_of(s) >= 0 || s == Symbol::H || s == Symbol::H_TS || s == Symbol::Q_TS;
}

using Bound = detail::BoundKernel;

// The one place a kernel's typed interface (hk::spec::NAME) is read: a kernel input the station
// fill does not provide, or a Jacobian column the model would drop, does not compile.
template <class K>
constexpr bool inputs_filled() {
  for (Symbol s : K::in_symbols)
    if (!filled(s)) return false;
  return true;
}
template <class K>
constexpr bool columns_chained() {
  for (Symbol s : K::col_symbols)
    if (!chained(s)) return false;
  return true;
}
template <class K>
const Bound& bound() {
  static_assert(inputs_filled<K>(), "a kernel takes an input that BladeModel::evaluate does not fill");
  static_assert(columns_chained<K>(), "a kernel has a Jacobian column that BladeModel::evaluate does not chain");
  static const Bound b = [] {
    Bound r;
    r.fn = K::fn;
    r.n_in = K::n_in, r.n_out = K::n_out, r.n_jac = K::n_jac;
    for (Symbol s : K::in_symbols) r.slot_of_input.push_back(slot(s));
    for (int j = 0; j < K::n_jac; ++j) {
      const Symbol s = K::col_symbols[static_cast<std::size_t>(j)];
      r.local_of_col.push_back(local_of(s));
      r.theta_of_col.push_back(theta_of(s));
      if (s == Symbol::H) r.h_col = j;
      if (s == Symbol::H_TS) r.hts_col = j;
      if (s == Symbol::Q_TS) r.qts_col = j;
    }
    return r;
  }();
  return b;
}

// Output layouts evaluate() relies on (every variant of a family shares its implicit kernel's).
namespace ks = hk::spec;
using AeroOut = ks::aero_unsteady::Out;
using InertiaOut = ks::inertia::Out;
using StructOut = ks::structural::Out;
template <class K>
constexpr bool aero_layout() {
  return K::n_out == 7 && K::Out::P_xa == 0 && K::Out::P_ya == 1 && K::Out::P_za == 2 && K::Out::q_xa == 3 &&
         K::Out::q_ya == 4 && K::Out::q_za == 5 && K::Out::Q == 6;
}
template <class K>
constexpr bool inertia_layout() {
  return K::n_out == 6 && K::Out::P_xi == 0 && K::Out::P_yi == 1 && K::Out::P_zi == 2 && K::Out::q_xi == 3 &&
         K::Out::q_yi == 4 && K::Out::q_zi == 5;
}
static_assert(aero_layout<ks::aero_unsteady>() && aero_layout<ks::aero_unsteady_ordered>() &&
                  aero_layout<ks::aero_unsteady_ordered_report>() && aero_layout<ks::aero_quasisteady>() &&
                  aero_layout<ks::aero_quasisteady_ordered>() && aero_layout<ks::aero_quasisteady_ordered_report>() &&
                  aero_layout<ks::aero_typical_section>() && aero_layout<ks::aero_typical_section_ordered>() &&
                  aero_layout<ks::aero_typical_section_ordered_report>(),
              "aerodynamic kernels: out = [P_xa, P_ya, P_za, q_xa, q_ya, q_za, Q]");
static_assert(inertia_layout<ks::inertia>() && inertia_layout<ks::inertia_ordered>() &&
                  inertia_layout<ks::inertia_ordered_report>(),
              "inertia kernels: out = [P_xi, P_yi, P_zi, q_xi, q_yi, q_zi]");
template <class... K>
constexpr bool all_aero_layout() { return (aero_layout<K>() && ...); }
template <class... K>
constexpr bool all_inertia_layout() { return (inertia_layout<K>() && ...); }
static_assert(all_aero_layout<ks::aero_unsteady_ordered_restore_drag, ks::aero_unsteady_ordered_restore_apparent_mass,
                              ks::aero_unsteady_ordered_restore_incidence_trig,
                              ks::aero_unsteady_ordered_restore_torsion_trig, ks::aero_unsteady_ordered_restore_all,
                              ks::aero_unsteady_ordered_restore_other, ks::aero_quasisteady_ordered_restore_drag,
                              ks::aero_quasisteady_ordered_restore_apparent_mass,
                              ks::aero_quasisteady_ordered_restore_incidence_trig,
                              ks::aero_quasisteady_ordered_restore_torsion_trig,
                              ks::aero_quasisteady_ordered_restore_all, ks::aero_quasisteady_ordered_restore_other>(),
              "restore kernels keep the aerodynamic output layout");
static_assert(all_inertia_layout<ks::inertia_ordered_restore_foreshortening, ks::inertia_ordered_restore_cg,
                                 ks::inertia_ordered_restore_section_inertia, ks::inertia_ordered_restore_pitch_trig,
                                 ks::inertia_ordered_restore_all, ks::inertia_ordered_restore_other>(),
              "restore kernels keep the inertia output layout");
static_assert(ks::structural::n_out == 6 && StructOut::M_v == 0 && StructOut::M_w == 1 && StructOut::c_vx == 2 &&
                  StructOut::c_wx == 3 && StructOut::c_phix == 4 && StructOut::c_phi == 5,
              "structural kernel: out = [M_v, M_w, c_vx, c_wx, c_phix, c_phi]");
static_assert(ks::aero_unsteady::Col::H >= 0, "the unsteady kernel has a Jacobian column for H");

const Bound& inertia_restore_kernel(InertiaRestore r) {
  switch (r) {
    case InertiaRestore::none: return bound<ks::inertia_ordered>();
    case InertiaRestore::foreshortening: return bound<ks::inertia_ordered_restore_foreshortening>();
    case InertiaRestore::cg: return bound<ks::inertia_ordered_restore_cg>();
    case InertiaRestore::section_inertia: return bound<ks::inertia_ordered_restore_section_inertia>();
    case InertiaRestore::pitch_trig: return bound<ks::inertia_ordered_restore_pitch_trig>();
    case InertiaRestore::all: return bound<ks::inertia_ordered_restore_all>();
    case InertiaRestore::other: return bound<ks::inertia_ordered_restore_other>();
  }
  throw std::logic_error("inertia_restore_kernel: unknown group");
}

template <class Unsteady, class Quasisteady>
const Bound& aero_pair(AeroModel a) {
  if (a == AeroModel::unsteady) return bound<Unsteady>();
  return bound<Quasisteady>();
}

const Bound& aero_restore_kernel(AeroModel a, AeroRestore r) {
  if (a == AeroModel::typical_section)
    throw std::invalid_argument("the restore kernels of docs/ordering.md 6.5 exist for the quasisteady and unsteady "
                                "aerodynamic models only, not for typical-section");
  switch (r) {
    case AeroRestore::none: return aero_pair<ks::aero_unsteady_ordered, ks::aero_quasisteady_ordered>(a);
    case AeroRestore::drag:
      return aero_pair<ks::aero_unsteady_ordered_restore_drag, ks::aero_quasisteady_ordered_restore_drag>(a);
    case AeroRestore::apparent_mass:
      return aero_pair<ks::aero_unsteady_ordered_restore_apparent_mass,
                       ks::aero_quasisteady_ordered_restore_apparent_mass>(a);
    case AeroRestore::incidence_trig:
      return aero_pair<ks::aero_unsteady_ordered_restore_incidence_trig,
                       ks::aero_quasisteady_ordered_restore_incidence_trig>(a);
    case AeroRestore::torsion_trig:
      return aero_pair<ks::aero_unsteady_ordered_restore_torsion_trig,
                       ks::aero_quasisteady_ordered_restore_torsion_trig>(a);
    case AeroRestore::all:
      return aero_pair<ks::aero_unsteady_ordered_restore_all, ks::aero_quasisteady_ordered_restore_all>(a);
    case AeroRestore::other:
      return aero_pair<ks::aero_unsteady_ordered_restore_other, ks::aero_quasisteady_ordered_restore_other>(a);
  }
  throw std::logic_error("aero_restore_kernel: unknown group");
}

const Bound& inertia_kernel(LoadsVariant l) {
  switch (l) {
    case LoadsVariant::implicit: return bound<ks::inertia>();
    case LoadsVariant::ordered: return bound<ks::inertia_ordered>();
    case LoadsVariant::ordered_report: return bound<ks::inertia_ordered_report>();
  }
  throw std::logic_error("inertia_kernel: unknown loads variant");
}

const Bound& aero_kernel(AeroModel a, LoadsVariant l) {
  switch (a) {
    case AeroModel::unsteady:
      return l == LoadsVariant::implicit  ? bound<ks::aero_unsteady>()
             : l == LoadsVariant::ordered ? bound<ks::aero_unsteady_ordered>()
                                          : bound<ks::aero_unsteady_ordered_report>();
    case AeroModel::quasisteady:
      return l == LoadsVariant::implicit  ? bound<ks::aero_quasisteady>()
             : l == LoadsVariant::ordered ? bound<ks::aero_quasisteady_ordered>()
                                          : bound<ks::aero_quasisteady_ordered_report>();
    case AeroModel::typical_section:
      return l == LoadsVariant::implicit  ? bound<ks::aero_typical_section>()
             : l == LoadsVariant::ordered ? bound<ks::aero_typical_section_ordered>()
                                          : bound<ks::aero_typical_section_ordered_report>();
  }
  throw std::logic_error("aero_kernel: unknown aerodynamic model");
}


}  // namespace

BladeModel::BladeModel(const Case& c, const Blade& blade, const structure::ModeSet& modes, ModelOptions options)
    : opt_(options), m_(modes.size()) {
  e1_ = blade.root_offset;
  beta_p_ = blade.precone;
  Rbar_ = 1.0 + e1_;  // the elastic blade spans the root offset to the tip: R = e1 + l
  bR_ = 0.5 * blade.chord_over_R * Rbar_;
  CD0_a_ = c.rotor.cd0 / c.rotor.lift_curve_slope;
  const auto& pr = blade.properties;
  // Stations: Gauss points of each element (section 4.3.4: 5 elements x 8 points).
  const int E = modes.elements();
  const int ng = opt_.gauss_per_element;
  std::vector<double> gx(static_cast<std::size_t>(ng)), gw(static_cast<std::size_t>(ng));
  structure::gauss_legendre01(ng, gx.data(), gw.data());
  double gx3[4], gw3[4];
  structure::gauss_legendre01(4, gx3, gw3);
  const double h = 1.0 / E;
  auto slopes = [&](double x, Eigen::VectorXd& vx, Eigen::VectorXd& wx) {
    vx.resize(m_);
    wx.resize(m_);
    for (int k = 0; k < m_; ++k) {
      const auto s = modes.eval(k, x);
      vx(k) = s.v_x;
      wx(k) = s.w_x;
    }
  };
  Ib_ = 0.0;
  std::vector<std::pair<double, double>> points;  // (x0, weight)
  if (opt_.span_gauss_points > 0) {
    std::vector<double> sx(static_cast<std::size_t>(opt_.span_gauss_points)), sw(sx.size());
    structure::gauss_legendre01(opt_.span_gauss_points, sx.data(), sw.data());
    for (std::size_t i = 0; i < sx.size(); ++i) points.emplace_back(sx[i], sw[i]);
  } else {
    for (int e = 0; e < E; ++e)
      for (int g = 0; g < ng; ++g)
        points.emplace_back((e + gx[static_cast<std::size_t>(g)]) * h, gw[static_cast<std::size_t>(g)] * h);
  }
  for (const auto& [px, pw] : points) {
      Station s;
      s.x0 = px;
      s.weight = pw;
      const int e = std::min(static_cast<int>(s.x0 / h), E - 1);
      s.m = pr.mass.at(s.x0);
      s.EI_lag = pr.lag_stiffness.at(s.x0);
      s.EI_flap = pr.flap_stiffness.at(s.x0);
      s.GJ = pr.torsion_stiffness.at(s.x0);
      s.I_m2 = s.m * std::pow(pr.km2.at(s.x0), 2);
      s.I_m3 = s.m * std::pow(pr.km3.at(s.x0), 2);
      s.x_I = pr.cg_offset.at(s.x0);
      s.x_A = pr.ac_offset.at(s.x0) / bR_;
      s.twist = blade.twist * s.x0;
      s.shape.resize(m_, 8);
      for (int k = 0; k < m_; ++k) {
        const auto ms = modes.eval(k, s.x0);
        s.shape.row(k) << ms.v, ms.w, ms.phi, ms.v_x, ms.w_x, ms.v_xx, ms.w_xx, ms.phi_x;
      }
      // Foreshortening matrix S(x0) = int_0^x0 (v_x v_x^T + w_x w_x^T) ds, by 4-point Gauss on each
      // element piece (the integrand is a quartic in s on each element: exact).
      s.S = Eigen::MatrixXd::Zero(m_, m_);
      Eigen::VectorXd vx, wx;
      for (int p = 0; p <= e; ++p) {
        const double a = p * h, b = (p == e) ? s.x0 : (p + 1) * h;
        for (int q = 0; q < 4; ++q) {
          slopes(a + gx3[q] * (b - a), vx, wx);
          s.S += gw3[q] * (b - a) * (vx * vx.transpose() + wx * wx.transpose());
        }
      }
      Ib_ += s.weight * s.m * std::pow(s.x0 + e1_, 2);
      st_.push_back(std::move(s));
    }
  // Eqn 5.36: Gamma = gamma I_b / (2 R^4), with I_b = int m (x0 + e1)^2 (flapping inertia).
  Gamma_ = c.rotor.lock_number * Ib_ / (2.0 * std::pow(Rbar_, 4));
  // Typical section at x_TS R (Ref. 13: 3/4 R): the nearest station.
  double best = 1e9;
  for (std::size_t i = 0; i < st_.size(); ++i) {
    const double d = std::fabs((st_[i].x0 + e1_) / Rbar_ - opt_.typical_section);
    if (d < best) {
      best = d;
      ts_ = static_cast<int>(i);
    }
  }
  // Root springs (hinges and control system) and linear damping of the finite-element model.
  Kroot_ = Eigen::MatrixXd::Zero(m_, m_);
  Eigen::VectorXd vx0(m_), wx0(m_), phi0(m_);
  for (int k = 0; k < m_; ++k) {
    const auto r = modes.eval(k, 0.0);
    vx0(k) = r.v_x;
    wx0(k) = r.w_x;
    phi0(k) = r.phi;
  }
  const auto& root = blade.root;
  if (root.type == RootType::articulated) {
    Kroot_ += root.flap_hinge.spring * wx0 * wx0.transpose() + root.lag_hinge.spring * vx0 * vx0.transpose();
  }
  if (root.pitch_spring) Kroot_ += *root.pitch_spring * phi0 * phi0.transpose();
  C_ = modes.modal_damping();

  const LoadsVariant inertia_loads = opt_.inertia_loads.value_or(opt_.loads);
  const LoadsVariant aero_loads = opt_.aero_loads.value_or(opt_.loads);
  if ((opt_.inertia_restore != InertiaRestore::none && inertia_loads != LoadsVariant::ordered) ||
      (opt_.aero_restore != AeroRestore::none && aero_loads != LoadsVariant::ordered))
    throw std::invalid_argument("a restore kernel (docs/ordering.md 6.5) restores terms of the ordered loads: "
                                "its family's loads must be 'ordered'");
  k_inertia_ = opt_.inertia_restore != InertiaRestore::none ? &inertia_restore_kernel(opt_.inertia_restore)
                                                             : &inertia_kernel(inertia_loads);
  k_struct_ = &bound<ks::structural>();
  k_aero_ = opt_.aero_restore != AeroRestore::none ? &aero_restore_kernel(opt_.aero, opt_.aero_restore)
                                                    : &aero_kernel(opt_.aero, aero_loads);
}

namespace {

// Gather a kernel's inputs from the station vector, call it, and return d(out)/d(local) rows.
struct Call {
  std::vector<double> in, out, jac;
};

void call(const Bound& k, const double* station, bool jacobians, Call& c) {
  c.in.resize(static_cast<std::size_t>(k.n_in));
  c.out.resize(static_cast<std::size_t>(k.n_out));
  const int* slots = k.slot_of_input.data();
  double* in = c.in.data();
  for (int i = 0; i < k.n_in; ++i) in[i] = station[slots[i]];
  if (jacobians) c.jac.resize(static_cast<std::size_t>(k.n_out * k.n_jac));
  k.fn(c.in.data(), c.out.data(), jacobians ? c.jac.data() : nullptr);
}

// The projection of the kernel Jacobians onto the modes (docs/performance.md, section "The linearization").
//
// At a station every virtual displacement and every chain-rule row is one of kBasis m-vectors, the
// station's basis b: the mode-shape columns v, w, phi, v_x, w_x, v_xx, w_xx, phi_x and the
// foreshortening vectors S y, S y*, S y** (u = -y.S y / 2). A kernel output o projects onto one basis
// vector with a scalar factor (kStructBasis, kLoadBasis: the signs and weights of the virtual work), and a local
// (an input the kernel differentiates) is one basis vector times a scalar in each of dR/dy, dR/dy*,
// dR/dy** (kChain). So
//   dR/dy^(q) = sum_stations  b  K_q  b^T,   K_q(a, c) = sum_o [basis(o) = a] f_o  d out_o / d local(q, c) g(q, c),
// where the scalars K are accumulated from the kernel Jacobians without touching an m-vector, the
// m x kBasis products b K_q are axpys, and the sum over the stations of (b K)_q b^T is one GEMM of all
// three quantities over all stations: [W_y; W_y*; W_y**] (3m x kBasis ns) times B^T (kBasis ns x m).
enum Basis { B_v, B_w, B_phi, B_vx, B_wx, B_Sy, B_Syd, B_Sydd, B_vxx, B_wxx, B_phix, kBasis };
constexpr int kShapeOfBasis[kBasis] = {kV, kW, kPhi, kVx, kWx, -1, -1, -1, kVxx, kWxx, kPhix};
// Per quantity q (0: y, 1: y*, 2: y**) and basis column c: the local whose derivative row is that basis
// vector, and its factor in units of the axial switch ax (-1: no such local; then the column is zero).
struct ChainEntry {
  int local;
  double ax_factor;  // 0: factor 1 (a shape row); else factor ax_factor * ax
};
constexpr ChainEntry kChain[3][kBasis] = {
    {{L_v, 0}, {L_w, 0}, {L_phi, 0}, {L_vx, 0}, {L_wx, 0}, {L_u, -1}, {L_ud, -1}, {L_udd, -1}, {L_vxx, 0}, {L_wxx, 0},
     {L_phix, 0}},
    {{L_vd, 0}, {L_wd, 0}, {L_phid, 0}, {L_vxd, 0}, {L_wxd, 0}, {L_ud, -1}, {L_udd, -2}, {-1, 0}, {-1, 0}, {-1, 0},
     {-1, 0}},
    {{L_vdd, 0}, {L_wdd, 0}, {L_phidd, 0}, {L_vxdd, 0}, {L_wxdd, 0}, {L_udd, -1}, {-1, 0}, {-1, 0}, {-1, 0}, {-1, 0},
     {-1, 0}}};
// The basis vector and sign of each output's virtual displacement (the residual of evaluate()):
// structural M_v dv_xx + M_w dw_xx + c_vx dv_x + c_wx dw_x + c_phix dphi_x + c_phi dphi; inertia and
// aerodynamic P_x du - P_y dv - P_z dw - q_x dphi + q_y dw_x - q_z dv_x (du through S y); Q: none.
constexpr int kStructBasis[6] = {B_vxx, B_wxx, B_vx, B_wx, B_phix, B_phi};
constexpr double kStructSign[6] = {1, 1, 1, 1, 1, 1};
constexpr int kLoadBasis[7] = {B_Sy, B_v, B_w, B_phi, B_wx, B_vx, -1};
constexpr double kLoadSign[7] = {1, -1, -1, -1, 1, -1, 0};
// The locals of the y** chain (kChain[2]): the kernel Jacobian columns evaluate_acceleration_jacobian projects.
constexpr bool accelerates(int local) {
  for (int c = 0; c < kBasis; ++c)
    if (kChain[2][c].local == local) return true;
  return false;
}
constexpr bool kAccelerationLocal[kLocals] = {
    accelerates(L_v),   accelerates(L_w),    accelerates(L_phi),   accelerates(L_vx),   accelerates(L_wx),
    accelerates(L_vd),  accelerates(L_wd),   accelerates(L_phid),  accelerates(L_vxd),  accelerates(L_wxd),
    accelerates(L_vdd), accelerates(L_wdd),  accelerates(L_phidd), accelerates(L_vxdd), accelerates(L_wxdd),
    accelerates(L_u),   accelerates(L_ud),   accelerates(L_udd),   accelerates(L_vxx),  accelerates(L_wxx),
    accelerates(L_phix)};
static_assert(kLocals == 21, "kAccelerationLocal lists every local");
// Columns of the scalar accumulator: the locals, then the parameters theta_G, theta_G_d, theta_G_dd,
// H, H_TS, Q_TS.
constexpr int kThetaCol = kLocals, kHCol = kLocals + 3, kHtsCol = kLocals + 4, kQtsCol = kLocals + 5,
              kAccCols = kLocals + 6;

// One term of the scalar accumulation: acc[to] += w coef jac[from] (coef: the output's sign in the
// virtual work times 1, Gamma or bR Gamma). The list of a kernel's terms is built once per
// evaluation from its Jacobian columns and outputs, so the station loop is a dense pass over it.
struct Term {
  int from, to;
  double coef;
};
constexpr int kMaxTerms = 7 * 64;

// Per thread (a BladeModel is shared by the threads of `hhcsim run --jobs`), reused by every
// evaluation: no heap allocation once the sizes are reached.
struct Workspace {
  Call ci, cs, ca, ck;
  Eigen::VectorXd d0, d1, d2, Sy, Syd, Sydd, qrow;
  Eigen::MatrixXd basis;  // m x kBasis ns: the stations' basis vectors
  Eigen::MatrixXd W;      // 3m x kBasis ns: (b K_y; b K_y*; b K_y**) of each station
  Eigen::MatrixXd RR;     // 3m x m: W B^T
  Term term_s[kMaxTerms], term_i[kMaxTerms], term_a[kMaxTerms];  // the accumulation terms of each kernel
  void size(int m, int ns) {
    if (basis.rows() != m || basis.cols() != kBasis * ns) {
      basis = Eigen::MatrixXd::Zero(m, kBasis * ns);
      W = Eigen::MatrixXd::Zero(3 * m, kBasis * ns);  // the columns no chain entry writes stay zero
      RR.resize(3 * m, m);
    }
  }
};

// Append the terms of outputs o0 <= o < o1 of kernel k (col_target: accumulator column of each Jacobian
// column, -1: unused).
int add_terms(const Bound& k, const int* col_target, const int* basis, const double* sign, double f, int o0, int o1,
              Term* terms, int n) {
  for (int o = o0; o < o1; ++o) {
    if (basis[o] < 0) continue;
    for (int j = 0; j < k.n_jac; ++j) {
      if (col_target[j] < 0) continue;
      if (n >= kMaxTerms) throw std::logic_error("BladeModel::evaluate: too many Jacobian terms for the workspace");
      terms[n++] = Term{o * k.n_jac + j, col_target[j] * kBasis + basis[o], f * sign[o]};
    }
  }
  return n;
}

inline void accumulate(const Term* terms, int n, const double* jac, double w, double* acc) {
  for (int i = 0; i < n; ++i) acc[terms[i].to] += (w * terms[i].coef) * jac[terms[i].from];
}

// dst (m-vector) += sum_a coef[a] basis.col(a) over the nonzero coefficients.
inline void combine(const double* basis, int m, const double* coef, double* dst) {
  for (int a = 0; a < kBasis; ++a) {
    const double ca = coef[a];
    if (ca == 0.0) continue;
    const double* b = basis + a * m;
    for (int k = 0; k < m; ++k) dst[k] += ca * b[k];
  }
}

}  // namespace

void BladeModel::evaluate(const Eigen::VectorXd& y, const Eigen::VectorXd& yd, const Eigen::VectorXd& ydd,
                          double psi, const Controls& ctl, const std::vector<double>& H, bool jacobians,
                          Evaluation& out, double h_predictor) const {
  evaluate_impl(y, yd, ydd, psi, ctl, H, jacobians ? Jacobians::all : Jacobians::none, out, h_predictor, nullptr);
}

void BladeModel::evaluate(const Eigen::VectorXd& y, const Eigen::VectorXd& yd, const Eigen::VectorXd& ydd,
                          double psi, const Controls& ctl, const std::vector<double>& H, bool jacobians,
                          Evaluation& out, double h_predictor, ParameterJacobians* pj) const {
  if (pj && !jacobians) throw std::invalid_argument("BladeModel::evaluate: parameter Jacobians need jacobians = true");
  evaluate_impl(y, yd, ydd, psi, ctl, H, jacobians ? Jacobians::all : Jacobians::none, out, h_predictor, pj);
}

void BladeModel::evaluate_acceleration_jacobian(const Eigen::VectorXd& y, const Eigen::VectorXd& yd,
                                                const Eigen::VectorXd& ydd, double psi, const Controls& ctl,
                                                const std::vector<double>& H, Evaluation& out,
                                                double h_predictor) const {
  evaluate_impl(y, yd, ydd, psi, ctl, H, Jacobians::acceleration, out, h_predictor, nullptr);
}

void BladeModel::evaluate_downwash(const Eigen::VectorXd& y, const Eigen::VectorXd& yd, const Eigen::VectorXd& ydd,
                                   double psi, const Controls& ctl, const std::vector<double>& H, Evaluation& out,
                                   double h_predictor) const {
  evaluate_impl(y, yd, ydd, psi, ctl, H, Jacobians::downwash, out, h_predictor, nullptr);
}

// what = all: R, R_y, R_y*, R_y** (and pj when given); acceleration: R and R_y** only, by the same
// operations (the accumulation terms, the W rows and the GEMM rows of y** are those of `all`).
void BladeModel::evaluate_impl(const Eigen::VectorXd& y, const Eigen::VectorXd& yd, const Eigen::VectorXd& ydd,
                               double psi, const Controls& ctl, const std::vector<double>& H, Jacobians what,
                               Evaluation& out, double h_predictor, ParameterJacobians* pj) const {
  const bool downwash = what == Jacobians::downwash;  // Q alone: no inertia, structural loads, residual
  const bool jacobians = what == Jacobians::all || what == Jacobians::acceleration;  // the kernels' Jacobians
  const bool all = what == Jacobians::all;                                            // R_y, R_y* (and pj) too
  const int ns_total = static_cast<int>(st_.size());
  if (pj) {
    pj->R_theta.setZero(m_, 3);
    pj->R_H.setZero(m_, ns_total);
    pj->R_TS.setZero(m_, 2);
    pj->Q_y.setZero(ns_total, m_);
    pj->Q_yd.setZero(ns_total, m_);
    pj->Q_ydd.setZero(ns_total, m_);
    pj->Q_theta.setZero(ns_total, 3);
  }
  const Bound& ki = *k_inertia_;
  const Bound& kst = *k_struct_;
  const Bound& ka = *k_aero_;
  if (downwash) {
    out.R.resize(0);
    out.R_y.resize(0, 0);
    out.R_yd.resize(0, 0);
    out.R_ydd.resize(0, 0);
  } else {
    out.R = Kroot_ * y + C_ * yd;
  }
  if (all) {
    out.R_y = Kroot_;
    out.R_yd = C_;
  } else if (jacobians) {
    out.R_y.resize(0, 0);
    out.R_yd.resize(0, 0);
  }
  if (jacobians) out.R_ydd.setZero(m_, m_);
  out.stations.resize(st_.size());
  const control::PitchValue root = ctl.root_pitch(psi);
  static thread_local Workspace ws;
  if (jacobians) ws.size(m_, ns_total);
  Call &ci = ws.ci, &cs = ws.cs, &ca = ws.ca;
  Eigen::VectorXd &d0 = ws.d0, &d1 = ws.d1, &d2 = ws.d2, &Sy = ws.Sy, &Syd = ws.Syd, &Sydd = ws.Sydd;
  // The station vector: the inputs that do not change along the span once, the station's own below.
  double sv[kSymbols] = {};
  using S = Symbol;
  auto at = [&sv](Symbol q) -> double& { return sv[slot(q)]; };
  at(S::theta_G_d) = root.dtheta;
  at(S::theta_G_dd) = root.ddtheta;
  at(S::H_TS) = opt_.aero == AeroModel::typical_section && H.size() >= 2 ? H[0] : 0.0;
  at(S::Q_TS) = opt_.aero == AeroModel::typical_section && H.size() >= 2 ? H[1] : 1.0;
  at(S::psi) = psi, at(S::e1) = e1_, at(S::beta_p) = beta_p_, at(S::mu) = ctl.mu;
  at(S::lambda) = ctl.lambda, at(S::Rbar) = Rbar_, at(S::bR) = bR_, at(S::CD0_a) = CD0_a_;
  at(S::k_nc) = opt_.apparent_mass ? 1.0 : 0.0;
  const bool unsteady_H = opt_.aero == AeroModel::unsteady && !H.empty();
  const double ax = opt_.axial_displacement ? 1.0 : 0.0;
  const double G_ = Gamma_, gq = bR_ * Gamma_;
  // Target accumulator column of each kernel Jacobian column (-1: not used by this evaluation).
  auto targets = [&](const Bound& k, int* t) {
    for (int j = 0; j < k.n_jac; ++j) {
      const int loc = k.local_of_col[static_cast<std::size_t>(j)];
      const int th = k.theta_of_col[static_cast<std::size_t>(j)];
      t[j] = loc >= 0 && (all || kAccelerationLocal[loc]) ? loc : -1;
      if (!pj) continue;
      if (th >= 0) t[j] = kThetaCol + th;
      if (j == k.h_col && opt_.aero == AeroModel::unsteady) t[j] = kHCol;
      if (j == k.hts_col && opt_.aero == AeroModel::typical_section) t[j] = kHtsCol;
      if (j == k.qts_col && opt_.aero == AeroModel::typical_section) t[j] = kQtsCol;
    }
  };
  constexpr int kMaxJac = 64;
  int ti[kMaxJac], ts[kMaxJac], ta[kMaxJac];
  Term *term_s = ws.term_s, *term_i = ws.term_i, *term_a = ws.term_a;
  int n_s = 0, n_i = 0, n_a = 0;
  if (jacobians) {
    if (ki.n_jac > kMaxJac || kst.n_jac > kMaxJac || ka.n_jac > kMaxJac)
      throw std::logic_error("BladeModel::evaluate: a kernel has more Jacobian columns than the workspace");
    targets(ki, ti);
    targets(kst, ts);
    targets(ka, ta);
    n_s = add_terms(kst, ts, kStructBasis, kStructSign, 1.0, 0, 6, term_s, 0);
    n_i = add_terms(ki, ti, kLoadBasis, kLoadSign, 1.0, 0, 6, term_i, 0);
    // Loads P = P_i + Gamma P_a, q = q_i + bR Gamma q_a: the force and moment rows separately.
    n_a = add_terms(ka, ta, kLoadBasis, kLoadSign, G_, 0, 3, term_a, 0);
    n_a = add_terms(ka, ta, kLoadBasis, kLoadSign, gq, 3, 6, term_a, n_a);
  }
  for (std::size_t n = 0; n < st_.size(); ++n) {
    const Station& s = st_[n];
    const double w = s.weight;
    // Kinematics at the station from the modal coordinates (Eqn 3.2).
    d0.noalias() = s.shape.transpose() * y;
    d1.noalias() = s.shape.transpose() * yd;
    d2.noalias() = s.shape.transpose() * ydd;
    at(S::v) = d0(kV), at(S::w) = d0(kW), at(S::phi) = d0(kPhi), at(S::v_x) = d0(kVx), at(S::w_x) = d0(kWx);
    at(S::v_d) = d1(kV), at(S::w_d) = d1(kW), at(S::phi_d) = d1(kPhi), at(S::v_x_d) = d1(kVx), at(S::w_x_d) = d1(kWx);
    at(S::v_dd) = d2(kV), at(S::w_dd) = d2(kW), at(S::phi_dd) = d2(kPhi), at(S::v_x_dd) = d2(kVx),
    at(S::w_x_dd) = d2(kWx);
    at(S::v_xx) = d0(kVxx), at(S::w_xx) = d0(kWxx), at(S::phi_x) = d0(kPhix);
    Sy.noalias() = s.S * y;
    Syd.noalias() = s.S * yd;
    Sydd.noalias() = s.S * ydd;
    if (opt_.axial_displacement) {
      at(S::u) = -0.5 * y.dot(Sy);
      at(S::u_d) = -y.dot(Syd);
      at(S::u_dd) = -(yd.dot(Syd) + y.dot(Sydd));
    } else {
      at(S::u) = at(S::u_d) = at(S::u_dd) = 0.0;
    }
    at(S::theta_G) = root.theta + s.twist;
    at(S::H) = unsteady_H ? H[n] : 0.0;
    at(S::x0) = s.x0, at(S::x_A) = s.x_A;
    at(S::s_rf) = 1.0;
    at(S::m) = s.m, at(S::x_I) = s.x_I, at(S::I_m2) = s.I_m2, at(S::I_m3) = s.I_m3;
    at(S::EI_lag) = s.EI_lag, at(S::EI_flap) = s.EI_flap, at(S::GJ) = s.GJ;

    if (!downwash) {
      call(ki, sv, jacobians, ci);
      call(kst, sv, jacobians, cs);
    }
    double Pa[7] = {0, 0, 0, 0, 0, 0, 0};
    if (opt_.aerodynamics) {
      if (opt_.reverse_flow == ReverseFlow::eqn_4_29) {
        // 4.29: s_rf = sign(U_y''), from the kinematics kernel at the same state.
        call(bound<ks::kinematics>(), sv, false, ws.ck);
        at(S::s_rf) = ws.ck.out[ks::kinematics::Out::U_y2] < 0.0 ? -1.0 : 1.0;
      }
      call(ka, sv, jacobians, ca);
      for (int i = 0; i < 7; ++i) Pa[i] = ca.out[static_cast<std::size_t>(i)];
      // H predictor: the loads are affine in H, so H_eff = H_f + kappa (Q - Q_f) is applied exactly
      // through the kernel's H column; the Jacobian gains kappa dloads/dH dQ/dlocal.
      if (opt_.aero == AeroModel::unsteady && h_predictor != 0.0 && H.size() == 2 * st_.size() && ka.h_col >= 0) {
        const double dH = h_predictor * (Pa[AeroOut::Q] - H[st_.size() + n]);
        if (!jacobians) {
          at(S::H) += dH;
          call(ka, sv, false, ca);
          for (int i = 0; i < 6; ++i) Pa[i] = ca.out[static_cast<std::size_t>(i)];
        } else {
          const int nj = ka.n_jac;
          for (int i = 0; i < 6; ++i) {
            const double dLdH = ca.jac[static_cast<std::size_t>(i * nj + ka.h_col)];
            Pa[i] += dH * dLdH;
            for (int j = 0; j < nj; ++j)
              ca.jac[static_cast<std::size_t>(i * nj + j)] += h_predictor * dLdH * ca.jac[static_cast<std::size_t>(AeroOut::Q * nj + j)];
          }
        }
      }
    }
    StationLoads& sl = out.stations[n];
    if (downwash) {
      sl = StationLoads{};
      sl.Q = Pa[AeroOut::Q];
      continue;
    }
    const double* Pi = ci.out.data();
    const double* Ps = cs.out.data();
    for (int i = 0; i < 3; ++i) {
      sl.P[i] = Pi[i] + G_ * Pa[i];
      sl.q[i] = Pi[3 + i] + gq * Pa[3 + i];
    }
    sl.v = at(S::v);
    sl.w = at(S::w);
    for (int i = 0; i < 6; ++i) sl.elastic[i] = Ps[i];
    sl.Q = Pa[AeroOut::Q];
    // Residual contributions (virtual work; docs/response.md).
    const auto& sh = s.shape;
    out.R += w * (Ps[0] * sh.col(kVxx) + Ps[1] * sh.col(kWxx) + Ps[2] * sh.col(kVx) + Ps[3] * sh.col(kWx) +
                  Ps[4] * sh.col(kPhix) + Ps[5] * sh.col(kPhi));
    out.R -= w * (sl.P[1] * sh.col(kV) + sl.P[2] * sh.col(kW) + sl.q[0] * sh.col(kPhi) - sl.q[1] * sh.col(kWx) +
                  sl.q[2] * sh.col(kVx));
    out.R += w * sl.P[0] * Sy;  // -int P_x du: the tension of the axial equation (4.3) through the foreshortening
    if (!jacobians) continue;
    // The station's basis vectors (column block n of ws.basis).
    double* bn = ws.basis.data() + static_cast<Eigen::Index>(n) * kBasis * m_;
    for (int a = 0; a < kBasis; ++a) {
      double* dst = bn + a * m_;
      const double* src = kShapeOfBasis[a] >= 0 ? sh.col(kShapeOfBasis[a]).data()
                          : a == B_Sy           ? Sy.data()
                          : a == B_Syd          ? Syd.data()
                                                : Sydd.data();
      std::copy(src, src + m_, dst);
    }
    // Scalars: acc(col, basis) = sum over outputs projecting onto that basis vector of factor * dout/dcol.
    double acc[kAccCols * kBasis] = {};
    accumulate(term_s, n_s, cs.jac.data(), w, acc);
    accumulate(term_i, n_i, ci.jac.data(), w, acc);
    if (opt_.aerodynamics) accumulate(term_a, n_a, ca.jac.data(), w, acc);
    // W_q (column block n) = b K_q: per basis column c, the local's accumulated column times its factor.
    const Eigen::Index ldw = ws.W.rows();
    for (int q = all ? 0 : 2; q < 3; ++q) {
      for (int c = 0; c < kBasis; ++c) {
        const ChainEntry& ce = kChain[q][c];
        if (ce.local < 0) continue;
        const double g = ce.ax_factor == 0.0 ? 1.0 : ce.ax_factor * ax;
        double coef[kBasis];
        for (int a = 0; a < kBasis; ++a) coef[a] = g * acc[ce.local * kBasis + a];
        double* dst = ws.W.data() + (static_cast<Eigen::Index>(n) * kBasis + c) * ldw + q * m_;
        std::fill(dst, dst + m_, 0.0);
        combine(bn, m_, coef, dst);
      }
    }
    if (!all) continue;
    // Direct dependence of the tension term on y: d/dy_j (P_x (S y)_k) = P_x S_kj.
    out.R_y += w * sl.P[0] * s.S;
    if (pj) {
      for (int th = 0; th < 3; ++th) combine(bn, m_, acc + (kThetaCol + th) * kBasis, pj->R_theta.col(th).data());
      if (opt_.aero == AeroModel::unsteady)
        combine(bn, m_, acc + kHCol * kBasis, pj->R_H.col(static_cast<Eigen::Index>(n)).data());
      if (opt_.aero == AeroModel::typical_section) {
        combine(bn, m_, acc + kHtsCol * kBasis, pj->R_TS.col(0).data());
        combine(bn, m_, acc + kQtsCol * kBasis, pj->R_TS.col(1).data());
      }
      if (opt_.aerodynamics) {
        // dQ/dlocal of this station through the chain: Q_q row n = sum_c g dQ/dlocal(q, c) b_c^T.
        const int nj = ka.n_jac;
        double gqv[kLocals] = {};
        for (int j = 0; j < nj; ++j) {
          const int loc = ka.local_of_col[static_cast<std::size_t>(j)];
          const int th = ka.theta_of_col[static_cast<std::size_t>(j)];
          const double dq = ca.jac[static_cast<std::size_t>(AeroOut::Q * nj + j)];
          if (loc >= 0) gqv[loc] += dq;
          else if (th >= 0) pj->Q_theta(static_cast<Eigen::Index>(n), th) += dq;
        }
        Eigen::MatrixXd* Qq[3] = {&pj->Q_y, &pj->Q_yd, &pj->Q_ydd};
        for (int q = 0; q < 3; ++q) {
          double coef[kBasis] = {};
          for (int c = 0; c < kBasis; ++c) {
            const ChainEntry& ce = kChain[q][c];
            if (ce.local >= 0) coef[c] = (ce.ax_factor == 0.0 ? 1.0 : ce.ax_factor * ax) * gqv[ce.local];
          }
          ws.qrow.setZero(m_);
          combine(bn, m_, coef, ws.qrow.data());
          Qq[q]->row(static_cast<Eigen::Index>(n)) = ws.qrow.transpose();
        }
      }
    }
  }
  if (!jacobians) return;
  if (!all) {
    // R_y** alone: the rows of the y** block of the GEMM below. A row's arithmetic in Eigen's GEMM
    // depends on the depth and on the register-block path its position in the row panel takes, so the
    // product starts at a multiple of the kernel's row block mr (the same paths as in the full
    // product; with rows, columns and depth large enough for the blocked GEMM in both). Otherwise
    // the full product.
    constexpr int mr = Eigen::internal::gebp_traits<double, double>::mr;
    const Eigen::Index r0 = (2 * m_ / mr) * mr, nr = 3 * m_ - r0, depth = ws.basis.cols();
    if (m_ >= 2 && nr >= 2 && nr + m_ + depth >= EIGEN_GEMM_TO_COEFFBASED_THRESHOLD &&
        4 * m_ + depth >= EIGEN_GEMM_TO_COEFFBASED_THRESHOLD)
      ws.RR.middleRows(r0, nr).noalias() = ws.W.middleRows(r0, nr) * ws.basis.transpose();
    else
      ws.RR.noalias() = ws.W * ws.basis.transpose();
    out.R_ydd += ws.RR.bottomRows(m_);
    return;
  }
  // The sum over the stations, all three quantities at once: one GEMM (3m x kBasis ns) (kBasis ns x m).
  ws.RR.noalias() = ws.W * ws.basis.transpose();
  out.R_y += ws.RR.topRows(m_);
  out.R_yd += ws.RR.middleRows(m_, m_);
  out.R_ydd += ws.RR.bottomRows(m_);
}

void finite_difference_jacobians(const BladeModel& model, const Eigen::VectorXd& y0, const Eigen::VectorXd& yd0,
                                 const Eigen::VectorXd& ydd0, double psi, const Controls& c, const std::vector<double>& H,
                                 double h_predictor, double step, Evaluation& ev) {
  const int m = model.modes();
  Eigen::VectorXd y = y0, yd = yd0, ydd = ydd0;
  Eigen::VectorXd* args[3] = {&y, &yd, &ydd};
  Eigen::MatrixXd* outs[3] = {&ev.R_y, &ev.R_yd, &ev.R_ydd};
  Evaluation ep, em;
  for (int a = 0; a < 3; ++a) {
    outs[a]->resize(m, m);
    for (int j = 0; j < m; ++j) {
      Eigen::VectorXd& x = *args[a];
      const double x0 = x(j), h = step * std::max(1.0, std::fabs(x0));
      x(j) = x0 + h;
      model.evaluate(y, yd, ydd, psi, c, H, false, ep, h_predictor);
      x(j) = x0 - h;
      model.evaluate(y, yd, ydd, psi, c, H, false, em, h_predictor);
      x(j) = x0;
      outs[a]->col(j) = (ep.R - em.R) / (2 * h);
    }
  }
}

}  // namespace hhc::response
