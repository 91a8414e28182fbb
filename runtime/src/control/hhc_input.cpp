// HHC pitch inputs, report section 6.5.1. Derivatives derived in docs/hhc.md section 2.
#include "hhc/control/hhc_input.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hhc::control {
namespace {

// theta_HH = a(psi) + A(psi) cos psi + B(psi) sin psi with a, A, B harmonic in w psi. Then
//   theta'  = a' + (A' + B) cos psi + (B' - A) sin psi
//   theta'' = a'' + (A'' + 2 B' - A) cos psi + (B'' - 2 A' - B) sin psi
struct Harmonic {  // f, f', f''
  double f, d, dd;
};

PitchValue combine(const Harmonic& a, const Harmonic& A, const Harmonic& B, double psi) {
  const double c = std::cos(psi);
  const double s = std::sin(psi);
  PitchValue v;
  v.theta = a.f + A.f * c + B.f * s;
  v.dtheta = a.d + (A.d + B.f) * c + (B.d - A.f) * s;
  v.ddtheta = a.dd + (A.dd + 2.0 * B.d - A.f) * c + (B.dd - 2.0 * A.d - B.f) * s;
  return v;
}

// amp sin(w psi + phi) and its derivatives.
Harmonic sine(double amp, double phi, double w, double psi) {
  const double arg = w * psi + phi;
  return {amp * std::sin(arg), amp * w * std::cos(arg), -amp * w * w * std::sin(arg)};
}

// ks sin(w psi) + kc cos(w psi) and its derivatives.
Harmonic sine_cosine(double ks, double kc, double w, double psi) {
  const double s = std::sin(w * psi);
  const double c = std::cos(w * psi);
  const double f = ks * s + kc * c;
  return {f, w * (ks * c - kc * s), -w * w * f};
}

}  // namespace

PitchValue evaluate(const AmplitudePhaseInput& in, double omega_hh, double psi) {
  // Eqns 6.85-6.87.
  return combine(sine(in.theta_0, in.phi_0, omega_hh, psi), sine(in.theta_C, in.phi_C, omega_hh, psi),
                 sine(in.theta_S, in.phi_S, omega_hh, psi), psi);
}

PitchValue evaluate(const SineCosineInput& in, double omega_hh, double psi) {
  // Eqns 6.88-6.90.
  return combine(sine_cosine(in.theta_0s, in.theta_0c, omega_hh, psi),
                 sine_cosine(in.theta_cs, in.theta_cc, omega_hh, psi),
                 sine_cosine(in.theta_ss, in.theta_sc, omega_hh, psi), psi);
}

SineCosineInput to_sine_cosine(const AmplitudePhaseInput& in) {
  // Eqn 6.91.
  SineCosineInput out;
  out.theta_0s = in.theta_0 * std::cos(in.phi_0);
  out.theta_0c = in.theta_0 * std::sin(in.phi_0);
  out.theta_cs = in.theta_C * std::cos(in.phi_C);
  out.theta_cc = in.theta_C * std::sin(in.phi_C);
  out.theta_ss = in.theta_S * std::cos(in.phi_S);
  out.theta_sc = in.theta_S * std::sin(in.phi_S);
  return out;
}

AmplitudePhaseInput to_amplitude_phase(const SineCosineInput& in) {
  AmplitudePhaseInput out;
  out.theta_0 = std::hypot(in.theta_0s, in.theta_0c);
  out.phi_0 = std::atan2(in.theta_0c, in.theta_0s);
  out.theta_C = std::hypot(in.theta_cs, in.theta_cc);
  out.phi_C = std::atan2(in.theta_cc, in.theta_cs);
  out.theta_S = std::hypot(in.theta_ss, in.theta_sc);
  out.phi_S = std::atan2(in.theta_sc, in.theta_ss);
  return out;
}

const char* component_name(HhcComponent c) {
  switch (c) {
    case HhcComponent::k0s: return "theta_0s";
    case HhcComponent::k0c: return "theta_0c";
    case HhcComponent::kcs: return "theta_cs";
    case HhcComponent::kcc: return "theta_cc";
    case HhcComponent::kss: return "theta_ss";
    case HhcComponent::ksc: return "theta_sc";
  }
  return "?";
}

HhcInputLayout::HhcInputLayout()
    : components_{HhcComponent::k0s, HhcComponent::k0c, HhcComponent::kcs,
                  HhcComponent::kcc, HhcComponent::kss, HhcComponent::ksc} {}

HhcInputLayout::HhcInputLayout(std::vector<HhcComponent> components)
    : components_(std::move(components)) {
  for (std::size_t i = 0; i < components_.size(); ++i) {
    for (std::size_t k = i + 1; k < components_.size(); ++k) {
      if (components_[i] == components_[k]) {
        throw std::invalid_argument(std::string("HhcInputLayout: duplicate component ") +
                                    component_name(components_[i]));
      }
    }
  }
}

int HhcInputLayout::index_of(HhcComponent c) const {
  const auto it = std::find(components_.begin(), components_.end(), c);
  return it == components_.end() ? -1 : static_cast<int>(it - components_.begin());
}

namespace {
double* field(SineCosineInput& in, HhcComponent c) {
  switch (c) {
    case HhcComponent::k0s: return &in.theta_0s;
    case HhcComponent::k0c: return &in.theta_0c;
    case HhcComponent::kcs: return &in.theta_cs;
    case HhcComponent::kcc: return &in.theta_cc;
    case HhcComponent::kss: return &in.theta_ss;
    case HhcComponent::ksc: return &in.theta_sc;
  }
  return nullptr;
}
}  // namespace

Eigen::VectorXd HhcInputLayout::pack(const SineCosineInput& in) const {
  SineCosineInput copy = in;
  Eigen::VectorXd theta(size());
  for (int i = 0; i < size(); ++i) theta(i) = *field(copy, components_[static_cast<std::size_t>(i)]);
  return theta;
}

SineCosineInput HhcInputLayout::unpack(const Eigen::VectorXd& theta) const {
  if (theta.size() != size()) throw std::invalid_argument("HhcInputLayout::unpack: size mismatch");
  SineCosineInput out;
  for (int i = 0; i < size(); ++i) *field(out, components_[static_cast<std::size_t>(i)]) = theta(i);
  return out;
}

std::array<double, 3> HhcInputLayout::channel_amplitudes(const Eigen::VectorXd& theta) const {
  const SineCosineInput in = unpack(theta);
  return {std::hypot(in.theta_0s, in.theta_0c), std::hypot(in.theta_cs, in.theta_cc),
          std::hypot(in.theta_ss, in.theta_sc)};
}

bool apply_amplitude_limit(const HhcInputLayout& layout, const AmplitudeLimit& limit,
                           Eigen::VectorXd& theta) {
  if (!(limit.max_amplitude > 0.0) || !std::isfinite(limit.max_amplitude)) {
    throw std::invalid_argument("apply_amplitude_limit: max_amplitude must be finite and > 0");
  }
  const std::array<double, 3> amp = layout.channel_amplitudes(theta);
  const double amax = std::max({amp[0], amp[1], amp[2]});
  if (!(amax > limit.max_amplitude)) return false;  // also false for NaN (left to the caller)
  if (limit.mode == AmplitudeLimit::Mode::kScaleVector) {
    theta *= limit.max_amplitude / amax;
    return true;
  }
  // Per channel: scale the (s, c) pair of every channel above the limit.
  static constexpr HhcComponent pairs[3][2] = {{HhcComponent::k0s, HhcComponent::k0c},
                                               {HhcComponent::kcs, HhcComponent::kcc},
                                               {HhcComponent::kss, HhcComponent::ksc}};
  for (int ch = 0; ch < 3; ++ch) {
    if (amp[static_cast<std::size_t>(ch)] <= limit.max_amplitude) continue;
    const double f = limit.max_amplitude / amp[static_cast<std::size_t>(ch)];
    for (HhcComponent c : pairs[ch]) {
      const int i = layout.index_of(c);
      if (i >= 0) theta(i) *= f;
    }
  }
  return true;
}

// ------------------------------------------------------------------ individual blade control
PitchValue evaluate(const IbcInput& in, double psi) {
  PitchValue v;
  for (const IbcHarmonic& h : in) {
    const Harmonic f = sine_cosine(h.s, h.c, static_cast<double>(h.order), psi);
    v.theta += f.f;
    v.dtheta += f.d;
    v.ddtheta += f.dd;
  }
  return v;
}

std::string ControlInput::name() const {
  if (kind == Kind::hhc) return component_name(component);
  return "ibc_" + std::to_string(order) + (kind == Kind::ibc_sin ? "s" : "c");
}

ControlInputSet ControlInputSet::hhc() {
  return ControlInputSet({HhcComponent::k0s, HhcComponent::k0c, HhcComponent::kcs, HhcComponent::kcc,
                          HhcComponent::kss, HhcComponent::ksc},
                         {});
}

ControlInputSet::ControlInputSet(std::vector<HhcComponent> hhc_components, std::vector<int> ibc_orders)
    : orders_(std::move(ibc_orders)), layout_(hhc_components) {
  for (HhcComponent c : hhc_components) inputs_.push_back({ControlInput::Kind::hhc, c, 0});
  for (std::size_t i = 0; i < orders_.size(); ++i) {
    if (orders_[i] < 1) throw std::invalid_argument("ControlInputSet: IBC orders must be >= 1");
    for (std::size_t j = 0; j < i; ++j)
      if (orders_[j] == orders_[i])
        throw std::invalid_argument("ControlInputSet: IBC order " + std::to_string(orders_[i]) + " given twice");
    inputs_.push_back({ControlInput::Kind::ibc_sin, HhcComponent::k0s, orders_[i]});
    inputs_.push_back({ControlInput::Kind::ibc_cos, HhcComponent::k0s, orders_[i]});
  }
  if (inputs_.empty()) throw std::invalid_argument("ControlInputSet: no inputs");
}

namespace {
std::vector<int> parse_orders(const std::string& list) {
  const std::string expect = "IBC orders as a list like 2-6 or 2,3,5 (integers 1..20), got '" + list + "'";
  std::vector<int> out;
  std::size_t pos = 0;
  auto number = [&](std::size_t& p) {
    std::size_t q = p;
    while (q < list.size() && list[q] >= '0' && list[q] <= '9') ++q;
    if (q == p || q - p > 2) throw std::invalid_argument(expect);
    const int v = std::stoi(list.substr(p, q - p));
    p = q;
    if (v < 1 || v > 20) throw std::invalid_argument(expect);
    return v;
  };
  while (true) {
    const int a = number(pos);
    int b = a;
    if (pos < list.size() && list[pos] == '-') {
      ++pos;
      b = number(pos);
      if (b < a) throw std::invalid_argument(expect);
    }
    for (int k = a; k <= b; ++k) out.push_back(k);
    if (pos == list.size()) break;
    if (list[pos] != ',') throw std::invalid_argument(expect);
    ++pos;
  }
  return out;
}
}  // namespace

ControlInputSet ControlInputSet::parse(const std::string& spec) {
  const std::vector<HhcComponent> all = {HhcComponent::k0s, HhcComponent::k0c, HhcComponent::kcs,
                                         HhcComponent::kcc, HhcComponent::kss, HhcComponent::ksc};
  const std::string expect = "hhc | ibc:LIST | hhc+ibc:LIST (LIST like 2-6 or 2,3,5), got '" + spec + "'";
  if (spec == "hhc") return hhc();
  std::vector<HhcComponent> comps;
  std::string rest;
  if (spec.rfind("hhc+ibc:", 0) == 0) {
    comps = all;
    rest = spec.substr(8);
  } else if (spec.rfind("ibc:", 0) == 0) {
    rest = spec.substr(4);
  } else {
    throw std::invalid_argument(expect);
  }
  try {
    return ControlInputSet(comps, parse_orders(rest));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) + " (" + expect + ")");
  }
}

std::vector<std::string> ControlInputSet::names() const {
  std::vector<std::string> n;
  for (const auto& i : inputs_) n.push_back(i.name());
  return n;
}

std::string ControlInputSet::spec() const {
  std::string s = layout_.size() == 6 ? "hhc" : "";
  if (layout_.size() != 6 && layout_.size() != 0) return "(custom)";
  if (orders_.empty()) return s;
  s += s.empty() ? "ibc:" : "+ibc:";
  for (std::size_t i = 0; i < orders_.size(); ++i) s += (i ? "," : "") + std::to_string(orders_[i]);
  return s;
}

void ControlInputSet::apply(const Eigen::VectorXd& theta, SineCosineInput& hhc, IbcInput& ibc) const {
  if (theta.size() != size()) throw std::invalid_argument("ControlInputSet::apply: theta has " +
                                                          std::to_string(theta.size()) + " entries, expected " +
                                                          std::to_string(size()));
  const int nh = layout_.size();
  hhc = nh > 0 ? layout_.unpack(theta.head(nh)) : SineCosineInput{};
  ibc.clear();
  for (std::size_t k = 0; k < orders_.size(); ++k) {
    const Eigen::Index i = nh + 2 * static_cast<Eigen::Index>(k);
    ibc.push_back({orders_[k], theta(i), theta(i + 1)});
  }
}

PitchValue ControlInputSet::pitch(const Eigen::VectorXd& theta, double omega_hh, double psi) const {
  SineCosineInput h;
  IbcInput b;
  apply(theta, h, b);
  PitchValue v = evaluate(h, omega_hh, psi);
  const PitchValue w = evaluate(b, psi);
  v.theta += w.theta;
  v.dtheta += w.dtheta;
  v.ddtheta += w.ddtheta;
  return v;
}

Eigen::VectorXd ControlInputSet::report_convention_signs() const {
  Eigen::VectorXd s = Eigen::VectorXd::Ones(size());
  for (int i = 0; i < size(); ++i) {
    const ControlInput& in = inputs_[static_cast<std::size_t>(i)];
    if (in.kind == ControlInput::Kind::hhc &&
        (in.component == HhcComponent::k0c || in.component == HhcComponent::kcc || in.component == HhcComponent::ksc))
      s(i) = -1.0;
  }
  return s;
}

Eigen::MatrixXd hhc_to_ibc_matrix() {
  // Rows: s_{N-1}, c_{N-1}, s_N, c_N, s_{N+1}, c_{N+1}; columns: 0s, 0c, cs, cc, ss, sc.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(6, 6);
  M(0, 2) = 0.5, M(0, 5) = -0.5;  // sin(w psi) cos psi, cos(w psi) sin psi -> sin((w-1) psi)
  M(1, 3) = 0.5, M(1, 4) = 0.5;   // cos(w psi) cos psi, sin(w psi) sin psi -> cos((w-1) psi)
  M(2, 0) = 1.0;
  M(3, 1) = 1.0;
  M(4, 2) = 0.5, M(4, 5) = 0.5;
  M(5, 3) = 0.5, M(5, 4) = -0.5;
  return M;
}

}  // namespace hhc::control
