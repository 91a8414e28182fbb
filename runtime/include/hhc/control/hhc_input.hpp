#pragma once
// HHC pitch inputs, report section 6.5.1 (Eqns 6.85-6.92).
//
// theta_HH(psi) is the higher harmonic blade-root pitch added to the trim pitch. Two equivalent
// formulations: amplitude/phase (6.85) and sine/cosine (6.88). Both give the value and the first and
// second derivatives with respect to the azimuth psi (6.86-6.87, 6.89-6.90), which the structural
// model needs. omega_hh is the HHC frequency in per-rev units, omega_HH / Omega (default N_b/rev).

#include <Eigen/Dense>

#include <array>
#include <string>
#include <vector>

namespace hhc::control {

// Value and psi-derivatives of the HHC pitch.
struct PitchValue {
  double theta = 0.0;    // theta_HH
  double dtheta = 0.0;   // d theta_HH / d psi   (report: theta with one star/dot)
  double ddtheta = 0.0;  // d2 theta_HH / d psi2
};

// First formulation, Eqn 6.85:
//   theta_HH = theta_0 sin(w psi + phi_0) + theta_C sin(w psi + phi_C) cos psi
//            + theta_S sin(w psi + phi_S) sin psi
struct AmplitudePhaseInput {
  double theta_0 = 0.0, phi_0 = 0.0;
  double theta_C = 0.0, phi_C = 0.0;
  double theta_S = 0.0, phi_S = 0.0;
};

// Second formulation, Eqn 6.88:
//   theta_HH = [theta_0s sin w psi + theta_0c cos w psi]
//            + [theta_cs sin w psi + theta_cc cos w psi] cos psi
//            + [theta_ss sin w psi + theta_sc cos w psi] sin psi
struct SineCosineInput {
  double theta_0s = 0.0, theta_0c = 0.0;
  double theta_cs = 0.0, theta_cc = 0.0;
  double theta_ss = 0.0, theta_sc = 0.0;
};

// Default HHC frequency: N_b/rev (the report's 4-bladed rotors use 4/rev).
inline double default_hhc_frequency(int n_blades) { return static_cast<double>(n_blades); }

// Eqns 6.85-6.87 (derived independently; see docs/hhc.md for the OCR check).
PitchValue evaluate(const AmplitudePhaseInput& in, double omega_hh, double psi);
// Eqns 6.88-6.90.
PitchValue evaluate(const SineCosineInput& in, double omega_hh, double psi);

// Eqn 6.91: theta sin(w psi + phi) = theta cos(phi) sin(w psi) + theta sin(phi) cos(w psi).
SineCosineInput to_sine_cosine(const AmplitudePhaseInput& in);
// Inverse of 6.91 (amplitudes >= 0, phases in (-pi, pi]).
AmplitudePhaseInput to_amplitude_phase(const SineCosineInput& in);

// Components of the control vector, Eqn 6.92 order.
enum class HhcComponent { k0s = 0, k0c = 1, kcs = 2, kcc = 3, kss = 4, ksc = 5 };
const char* component_name(HhcComponent c);  // "theta_0s", ...

// The control vector theta of Eqn 6.92, or a subset of it ("or an appropriate subset").
class HhcInputLayout {
 public:
  // All six components in the order of 6.92: [0s, 0c, cs, cc, ss, sc].
  HhcInputLayout();
  // A subset, in the given order; duplicates throw std::invalid_argument.
  explicit HhcInputLayout(std::vector<HhcComponent> components);

  int size() const { return static_cast<int>(components_.size()); }
  const std::vector<HhcComponent>& components() const { return components_; }
  // Index of a component in theta, or -1 when absent.
  int index_of(HhcComponent c) const;

  Eigen::VectorXd pack(const SineCosineInput& in) const;
  // Components absent from the layout are zero.
  SineCosineInput unpack(const Eigen::VectorXd& theta) const;

  // Amplitude sqrt(s^2 + c^2) of each of the three channels (collective 0, cos psi C, sin psi S)
  // as present in theta; an absent component counts as zero.
  std::array<double, 3> channel_amplitudes(const Eigen::VectorXd& theta) const;

 private:
  std::vector<HhcComponent> components_;
};

// ---------------------------------------------------------------------------------------------
// Individual blade control (beyond the report): rotating-frame root-pitch harmonics of each blade,
//   theta_IBC(psi) = sum_k [s_k sin(n_k psi) + c_k cos(n_k psi)],
// psi the blade's own azimuth (every blade gets the same function of its azimuth, as the HHC pitch
// of 6.88 for identical blades). Added to the trim and HHC pitch (response::Controls::root_pitch).
struct IbcHarmonic {
  int order = 2;   // n_k per rev, >= 1
  double s = 0.0;  // sine amplitude
  double c = 0.0;  // cosine amplitude
};
using IbcInput = std::vector<IbcHarmonic>;
PitchValue evaluate(const IbcInput& in, double psi);

// One entry of a general control vector theta: an HHC component of 6.92 or one IBC sine / cosine.
struct ControlInput {
  enum class Kind { hhc, ibc_sin, ibc_cos };
  Kind kind = Kind::hhc;
  HhcComponent component = HhcComponent::k0s;  // kind hhc
  int order = 0;                               // kind ibc_*
  std::string name() const;                    // "theta_0s" ... | "ibc_2s" | "ibc_2c"
};

// A control vector theta made of any subset of the HHC components (6.92) followed by, or instead
// of, any IBC harmonics (sine then cosine of each order, in the given order).
class ControlInputSet {
 public:
  ControlInputSet() : ControlInputSet(hhc()) {}
  static ControlInputSet hhc();  // the six of 6.92, in order (the report's control vector)
  // HHC components (any subset, may be empty) and IBC orders (each >= 1, no duplicates).
  ControlInputSet(std::vector<HhcComponent> hhc_components, std::vector<int> ibc_orders);
  // "hhc" | "ibc:LIST" | "hhc+ibc:LIST", LIST = "2-6" or "2,3,5" (or a mix "2,4-6"). Throws
  // std::invalid_argument with a message naming the expectation.
  static ControlInputSet parse(const std::string& spec);

  int size() const { return static_cast<int>(inputs_.size()); }
  const std::vector<ControlInput>& inputs() const { return inputs_; }
  std::vector<std::string> names() const;
  const std::vector<int>& ibc_orders() const { return orders_; }
  const HhcInputLayout& hhc_layout() const { return layout_; }
  bool is_hhc_only() const { return orders_.empty(); }
  bool is_full_hhc() const { return orders_.empty() && layout_.size() == 6; }
  std::string spec() const;  // canonical form for parse

  // The pitch of theta (any units: the harmonics get theta's units) into the HHC and IBC parts.
  void apply(const Eigen::VectorXd& theta, SineCosineInput& hhc, IbcInput& ibc) const;
  // Pitch (and psi-derivatives) of theta at psi with the HHC frequency omega_hh: the sum of 6.88
  // and the IBC harmonics. Linear in theta: unit_pitch(e_k) is the derivative by theta_k.
  PitchValue pitch(const Eigen::VectorXd& theta, double omega_hh, double psi) const;
  // +1, or -1 for the HHC cosine components (0c, cc, sc): the flip of the "report" convention.
  Eigen::VectorXd report_convention_signs() const;

 private:
  std::vector<ControlInput> inputs_;
  std::vector<int> orders_;
  HhcInputLayout layout_;
};

// The IBC inputs equivalent to the full HHC vector of 6.92 at omega_hh = N_b (product to sum):
// theta_ibc = M theta_hhc with theta_ibc in the order of ControlInputSet({}, {N_b-1, N_b, N_b+1}):
//   s_{N-1} = (cs - sc)/2, c_{N-1} = (cc + ss)/2, s_N = 0s, c_N = 0c, s_{N+1} = (cs + sc)/2,
//   c_{N+1} = (cc - ss)/2.
Eigen::MatrixXd hhc_to_ibc_matrix();

// Limit on HHC amplitude: every channel amplitude sqrt(s^2 + c^2) <= max_amplitude.
struct AmplitudeLimit {
  enum class Mode {
    kScaleVector,   // scale the whole theta by one factor (keeps the direction of the command)
    kScaleChannel,  // scale only the channels above the limit (keeps each channel's phase)
  };
  double max_amplitude = 0.0;
  Mode mode = Mode::kScaleVector;
};

// Applies the limit; returns true when theta was changed. max_amplitude <= 0 or non-finite throws
// std::invalid_argument.
bool apply_amplitude_limit(const HhcInputLayout& layout, const AmplitudeLimit& limit,
                           Eigen::VectorXd& theta);

}  // namespace hhc::control
