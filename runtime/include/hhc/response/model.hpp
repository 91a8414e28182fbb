// The blade equations of motion in modal form (Eqns 3.4, 3.24), built from the generated kernels.
//
// At each spanwise Gauss station the generalized coordinates y and their azimuth derivatives give
// the kinematic inputs through the mode shapes; the generated inertia, aerodynamic and structural
// kernels give the section loads; a virtual-work projection gives the generalized forces:
//
//   R_k(y, y*, y**; psi) = int [ M_v dv_xx + M_w dw_xx + c_vx dv_x + c_wx dw_x + c_phix dphi_x + c_phi dphi ]_k
//                        - int [ P_y dv + P_z dw + q_x dphi - q_y dw_x + q_z dv_x ]_k - int P_x du_k
//                        + (K_root y)_k + (C y*)_k = 0,
//
// with P = P_i + Gamma P_a and q = q_i + bR Gamma q_a (Eqns 5.35, 5.36), du the virtual foreshortening
// du(x) = -int_0^x (v_x dv_x + w_x dw_x), K_root the hinge and control-system springs and C the linear
// structural and hinge damping of the finite-element model. Each physical term enters once:
// inertia (mass, Coriolis, centrifugal, tension) only through the generated inertia loads.
// docs/response.md derives it.
#pragma once

#include <Eigen/Dense>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hhc/case.hpp"
#include "hhc/control/hhc_input.hpp"
#include "hhc/structure/modes.hpp"

namespace hhc::response {

enum class AeroModel { quasisteady, unsteady, typical_section };
enum class LoadsVariant { implicit, ordered, ordered_report };
enum class ReverseFlow { eqn_4_31, eqn_4_29 };
// The restore kernels of the attribution (docs/ordering.md 6.5): the consistent ordered kernel with
// one group of its dropped terms exact (generated NAME_ordered_restore_GROUP; "other": the dropped
// terms of no group). Used only where that family's loads are `ordered`.
enum class InertiaRestore { none, foreshortening, cg, section_inertia, pitch_trig, all, other };
enum class AeroRestore { none, drag, apparent_mass, incidence_trig, torsion_trig, all, other };

const char* to_string(AeroModel a);
const char* to_string(LoadsVariant l);

struct ModelOptions {
  AeroModel aero = AeroModel::unsteady;
  bool apparent_mass = true;            // k_nc of the kernels (section 7.3.1 comparison)
  LoadsVariant loads = LoadsVariant::implicit;
  ReverseFlow reverse_flow = ReverseFlow::eqn_4_31;
  bool axial_displacement = true;       // u, u*, u** in the loads (the report neglects them)
  int gauss_per_element = 8;            // the report: 5 elements x 8 points (section 4.3.4)
  int span_gauss_points = 0;            // > 0: this many Gauss-Legendre points over the whole span instead
                                        // (the hub-load integration of Eqn 5.45 uses 16)
  double typical_section = 0.75;        // x_TS / R of the Ref. 13 formulation
  bool aerodynamics = true;             // false: in vacuum (linearization tests)
  // `loads` of one kernel family only (the attribution formulations of docs/ordering.md section 6:
  // e.g. implicit inertia with ordered aerodynamics); unset: `loads`.
  std::optional<LoadsVariant> aero_loads, inertia_loads;
  // A group of dropped terms restored in the ordered inertia / aerodynamic kernel (docs/ordering.md
  // 6.5); none: the ordered kernel itself. The BladeModel refuses a restore of a family whose loads
  // are not `ordered`, and an aerodynamic restore with the typical-section model (not generated).
  InertiaRestore inertia_restore = InertiaRestore::none;
  AeroRestore aero_restore = AeroRestore::none;
};

// The formulations of `hhc-verify formulations` (docs/ordering.md section 6), by name:
//   implicit | ordered | ordered-report                 the `--loads` variants;
//   aero-ordered | aero-ordered-report                  ordered aerodynamic, implicit inertia loads;
//   inertia-ordered | inertia-ordered-report            ordered inertia, implicit aerodynamic loads;
//   ordered+GROUP                                       ordered, one group of dropped terms restored
//     (docs/ordering.md 6.5): inertia groups foreshortening, cg, section-inertia, pitch-trig,
//     inertia-all, inertia-other; aerodynamic groups drag, apparent-mass, incidence-trig,
//     torsion-trig, aero-all, aero-other; ordered+all: inertia-all and aero-all together.
// Throws std::invalid_argument for any other name (the message lists them).
void apply_formulation(const std::string& name, ModelOptions& mo);
std::vector<std::string> formulation_names();

// Flight condition and controls (Eqn 4.1). Angles in radians.
struct Controls {
  double mu = 0.0;
  double lambda = 0.0;
  double theta0 = 0.0, theta1s = 0.0, theta1c = 0.0;
  control::SineCosineInput hhc;  // Eqn 6.88
  double hhc_frequency = 4.0;    // per rev
  control::IbcInput ibc;         // individual blade control harmonics (beyond the report), radians
  // Total geometric pitch at the root (without twist) and its psi derivatives.
  control::PitchValue root_pitch(double psi) const;
};

// One spanwise Gauss station.
struct Station {
  double x0 = 0.0, weight = 0.0;
  double m = 0.0, x_I = 0.0, I_m2 = 0.0, I_m3 = 0.0, EI_lag = 0.0, EI_flap = 0.0, GJ = 0.0;
  double x_A = 0.0;   // over the semichord (kernel convention)
  double twist = 0.0; // theta_b(x0)
  // Mode shapes (rows: modes) for v, w, phi, v_x, w_x, v_xx, w_xx, phi_x.
  Eigen::MatrixXd shape;  // m x 8
  Eigen::MatrixXd S;      // m x m: S_kl = int_0^x0 (v_x,k v_x,l + w_x,k w_x,l), the foreshortening
};

enum ShapeIndex { kV = 0, kW = 1, kPhi = 2, kVx = 3, kWx = 4, kVxx = 5, kWxx = 6, kPhix = 7 };

// Per-station results of one evaluation (for unsteady aerodynamics and hub loads).
struct StationLoads {
  double P[3] = {0, 0, 0};  // combined P_i + Gamma P_a, e frame, over m0 Omega^2 l
  double q[3] = {0, 0, 0};  // combined q_i + bR Gamma q_a, over m0 Omega^2 l^2
  double v = 0, w = 0;      // elastic-axis displacement (for the moment arms of Eqn 5.40)
  double Q = 0.0;           // 3/4-chord downwash (drives the augmented states)
  double elastic[6] = {0, 0, 0, 0, 0, 0};  // structural kernel: M_v, M_w, c_vx, c_wx, c_phix, c_phi
};

// Derivatives of the residual with respect to quantities that are not functions of the modal
// coordinates (filled by BladeModel::evaluate when requested, with jacobians = true).
struct ParameterJacobians {
  // dR/d(theta_G, theta_G_d, theta_G_dd) for a pitch change applied uniformly along the span (the
  // HHC pitch is the same at every station): m x 3, summed over the stations.
  Eigen::MatrixXd R_theta;
  // Unsteady model: dR/dH_n of the H value each station's loads use (m x stations; with the H
  // predictor this is the derivative with respect to H_f, and dR/dQ_f = -h_predictor R_H).
  Eigen::MatrixXd R_H;
  // Typical-section model: dR/d(H_TS, Q_TS) of the two values every station's loads use (m x 2).
  Eigen::MatrixXd R_TS;
  // Unsteady model: the 3/4-chord downwash of each station (which drives the augmented states):
  // dQ_n/dy, dQ_n/dy*, dQ_n/dy** (stations x m) and dQ_n/d(theta_G, theta_G_d, theta_G_dd) (stations x 3).
  Eigen::MatrixXd Q_y, Q_yd, Q_ydd, Q_theta;
};

struct Evaluation {
  Eigen::VectorXd R;               // residual, m
  Eigen::MatrixXd R_y, R_yd, R_ydd;  // Jacobians, m x m (filled when requested)
  std::vector<StationLoads> stations;
};

namespace detail {
struct BoundKernel;  // a generated kernel bound to the station vector (response/model.cpp)
}

class BladeModel {
 public:
  // blade: the tuned blade (structure::apply_frequency_targets) whose modes are `modes`.
  BladeModel(const Case& c, const Blade& blade, const structure::ModeSet& modes, ModelOptions options);

  int modes() const { return m_; }
  const std::vector<Station>& stations() const { return st_; }
  const ModelOptions& options() const { return opt_; }
  double Gamma() const { return Gamma_; }
  double Ib() const { return Ib_; }
  double bR() const { return bR_; }
  double Rbar() const { return Rbar_; }
  double e1() const { return e1_; }
  double beta_p() const { return beta_p_; }
  int typical_station() const { return ts_; }  // nearest station to x_TS (typical-section model)
  const Eigen::MatrixXd& root_stiffness() const { return Kroot_; }
  const Eigen::MatrixXd& linear_damping() const { return C_; }

  // Residual of the equations of motion at azimuth psi and, when `jacobians`, its exact
  // derivatives with respect to y, y*, y** (H held: the frozen-H linearization, section 3.4.1).
  // H: per station value of the unsteady quantity (unsteady model) or, for the typical section,
  // H_TS and Q_TS at index 0 and 1; ignored for quasisteady. For the unsteady model, H may also
  // carry the frozen downwash Q_f of each station after the H values (size 2 x stations): then the
  // loads use H_f + h_predictor (Q - Q_f), exactly affine in H, which has the same fixed point and
  // speeds up the iteration on H (docs/response.md); h_predictor = 0 is the frozen-H linearization.
  void evaluate(const Eigen::VectorXd& y, const Eigen::VectorXd& yd, const Eigen::VectorXd& ydd, double psi,
                const Controls& c, const std::vector<double>& H, bool jacobians, Evaluation& out,
                double h_predictor = 0.0) const;
  // The same, and (jacobians must be true) the parameter Jacobians `pj` (see ParameterJacobians;
  // R, R_y, R_yd, R_ydd are identical to those of the overload above).
  void evaluate(const Eigen::VectorXd& y, const Eigen::VectorXd& yd, const Eigen::VectorXd& ydd, double psi,
                const Controls& c, const std::vector<double>& H, bool jacobians, Evaluation& out,
                double h_predictor, ParameterJacobians* pj) const;
  // The residual and only its acceleration Jacobian R_y** (what the hub loads need: R is linear in
  // y**, so y**_eom = y** - R_y**^-1 R), without R_y, R_y* and the parameter Jacobians: only the
  // kernel Jacobian columns of the acceleration inputs are projected through the shape functions.
  // The same arithmetic as evaluate(..., jacobians = true, ...): out.R, out.R_ydd and out.stations are
  // bitwise those of that overload (tests/test_response.cpp); out.R_y and out.R_yd are emptied.
  void evaluate_acceleration_jacobian(const Eigen::VectorXd& y, const Eigen::VectorXd& yd, const Eigen::VectorXd& ydd,
                                      double psi, const Controls& c, const std::vector<double>& H, Evaluation& out,
                                      double h_predictor = 0.0) const;
  // The 3/4-chord downwash alone (what the hub model's H needs): out.stations[n].Q bitwise that of
  // evaluate(..., jacobians = false, ...) with the same arguments, from the aerodynamic kernel only
  // (no inertia or structural loads, no residual); the other station fields are zero, out.R and the
  // Jacobians emptied.
  void evaluate_downwash(const Eigen::VectorXd& y, const Eigen::VectorXd& yd, const Eigen::VectorXd& ydd, double psi,
                         const Controls& c, const std::vector<double>& H, Evaluation& out,
                         double h_predictor = 0.0) const;

 private:
  enum class Jacobians { none, all, acceleration, downwash };  // downwash: none, and only StationLoads::Q
  void evaluate_impl(const Eigen::VectorXd& y, const Eigen::VectorXd& yd, const Eigen::VectorXd& ydd, double psi,
                     const Controls& c, const std::vector<double>& H, Jacobians what, Evaluation& out,
                     double h_predictor, ParameterJacobians* pj) const;
  ModelOptions opt_;
  int m_ = 0;
  double Gamma_ = 0, Ib_ = 0, bR_ = 0, Rbar_ = 0, e1_ = 0, beta_p_ = 0, CD0_a_ = 0;
  int ts_ = 0;
  std::vector<Station> st_;
  Eigen::MatrixXd Kroot_, C_;
  // The generated kernels of these options, bound at compile time through their typed interface
  // (generated/interface.hpp, hhc::kernels::spec; response/model.cpp).
  const detail::BoundKernel* k_inertia_ = nullptr;
  const detail::BoundKernel* k_aero_ = nullptr;
  const detail::BoundKernel* k_struct_ = nullptr;
};

// Central-difference Jacobians R_y, R_y*, R_y** of the same evaluation (same kernels, same H and
// predictor gain), relative step `step` (|x| >= 1 floor): the `--jacobian fd` path. ev.R must hold the
// residual at (y, yd, ydd); the three Jacobians of ev are overwritten.
void finite_difference_jacobians(const BladeModel& model, const Eigen::VectorXd& y, const Eigen::VectorXd& yd,
                                 const Eigen::VectorXd& ydd, double psi, const Controls& c, const std::vector<double>& H,
                                 double h_predictor, double step, Evaluation& ev);

}  // namespace hhc::response
