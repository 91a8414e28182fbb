// The full linearization of the unsteady model: the finite-state augmented states of every
// spanwise station (Eqns 4.21, 4.56, 4.57) join the perturbation state (docs/response.md section 3).
//
// Perturbation state x = [dy (m); dy* (m); dX_1,1 dX_2,1 ... dX_1,ns dX_2,ns], n = 2m + 2 ns.
// At each station s, with k_s = U_y0''/bR = (x0 + e1)/bR constant (4.57):
//
//   dX_s* = [0 1; A21_s A22_s] dX_s + [0; dQ_s]                  (4.21: linear, time-invariant)
//   dH_s  = 0.006825 k_s^2 dX_1,s + 0.10805 k_s dX_2,s            (4.22)
//   R_y dy + R_y* dy* + R_y** dy** + R_H dH = 0                  (the loads' H column)
//   dQ_s  = Q_y,s dy + Q_y*,s dy* + Q_y**,s dy**                  (the kernel's Q output row)
//
// R_y, R_y*, R_y**, R_H and Q_y, Q_y*, Q_y** are the generated kernels' exact Jacobians
// (BladeModel::evaluate with ParameterJacobians), nothing else.
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

#include "hhc/response/hover.hpp"
#include "hhc/response/model.hpp"
#include "hhc/response/periodic.hpp"

namespace hhc::response {

// Stability linearization of the unsteady model: full = the augmented states of every station in
// the perturbation state; frozen_H = H held at its base value (hover.cpp, periodic.cpp).
enum class Linearization { full, frozen_H };
const char* to_string(Linearization l);

// An exponent of the full linearization: structural (a mode) or aerodynamic (a station).
struct AugmentedExponent : FloquetExponent {
  bool structural = true;       // false: an aerodynamic-state exponent
  int station = 0;              // aerodynamic: the station (1-based, root to tip)
  double station_x = 0.0;       // aerodynamic: its x0 (over l)
  double participation = 1.0;   // participation of its mode (structural) or station (aerodynamic)
  bool resolved = true;         // Floquet: false when |multiplier| is below the integration's
                                // resolution; real/imag are then the psi-averaged system's
};

// Coefficients of 4.21/4.22 at one station that carries aerodynamic states.
struct StationAero {
  double k = 0.0;          // reduced frequency U_y0''/bR
  double a21 = 0.0, a22 = 0.0;  // 4.57
  double h1 = 0.0, h2 = 0.0;    // dH = h1 dX1 + h2 dX2 (4.22)
  int station = 0;         // the model station (0-based, root to tip)
  double x0 = 0.0;         // its x0 (over l)
};
// The stations whose augmented states enter the full linearization: every station (unsteady
// model), or the typical station alone (typical-section model: its H_TS and Q_TS drive every
// station's lift, Ref. 13); empty for quasisteady aerodynamics.
std::vector<StationAero> station_aero(const BladeModel& model);
// Whether the model has aerodynamic states (unsteady or typical-section): the models for which the
// full linearization differs from frozen H.
bool has_aerodynamic_states(AeroModel aero);

// The psi-dependent blocks of the full linearization at one azimuth:
//   dy** = Kq [dy; dy*] - P dH,       dQ = Gq [dy; dy*] + Qydd dy**.
struct AugmentedBlocks {
  Eigen::MatrixXd Kq;    // m x 2m  (-R_y**^-1 [R_y R_y*])
  Eigen::MatrixXd P;     // m x ns  (R_y**^-1 R_H)
  Eigen::MatrixXd Gq;    // ns x 2m ([Q_y Q_y*])
  Eigen::MatrixXd Qydd;  // ns x m
};

// Blocks about (y, y*, y**) at psi with the per-station H (the base value the loads use) and the
// frozen-H Jacobians; jacobian = fd replaces R_y, R_y*, R_y** by central differences of the same
// kernels (R_H and the Q row stay the kernels' exact ones).
// Typical-section model: H = [H_TS, Q_TS] (the values every station's lift uses), one aerodynamic
// station (the typical one, ts), and the loads depend on Q_TS as well, which is the typical
// station's downwash: dQ_TS = Q_y,ts dy + Q_y*,ts dy* + Q_y**,ts dy**. With R_TS = dR/d(H_TS, Q_TS)
// (the kernel's columns) the loads' Jacobians become R_y + R_TS,Q Q_y,ts (and * and **), P =
// (R_y** + R_TS,Q Q_y**,ts)^-1 R_TS,H, and the Q row is the typical station's.
void augmented_blocks(const BladeModel& model, const Eigen::VectorXd& y, const Eigen::VectorXd& yd,
                      const Eigen::VectorXd& ydd, double psi, const Controls& c, const std::vector<double>& H,
                      JacobianMode jacobian, double fd_step, AugmentedBlocks& out);

// The dense augmented matrix A of x* = A x (n x n) from the blocks.
Eigen::MatrixXd augmented_matrix(const AugmentedBlocks& b, const std::vector<StationAero>& aero);

// Structured product Y = A X (X: n x c) without forming A: cost c (2 ns + 3 m ns + 2 m^2 + ...)
// instead of c n^2.
void augmented_apply(const AugmentedBlocks& b, const std::vector<StationAero>& aero, const Eigen::MatrixXd& X,
                     Eigen::MatrixXd& Y);
// The same without the constant aerodynamic blocks [0 1; A21 A22] of 4.21 (the A0 of
// SplitPeriodicSystem, floquet_integrator.hpp): Y = (A - A0) X.
void augmented_apply_coupling(const AugmentedBlocks& b, const std::vector<StationAero>& aero, const Eigen::MatrixXd& X,
                              Eigen::MatrixXd& Y);

// Labels of the eigenvalues of a first-order system with state [dy; dy*; aerodynamic states]
// (n_aero = 2 ns, 0 for the 2m-state systems: quasisteady and frozen H) by participation factors
// p_ji = |W_ij V_ji| (V right eigenvectors, W = V^-1): scale-free. The 2m eigenvalues with the
// largest structural participation are structural (a conjugate pair both or neither); each vacuum
// mode receives exactly one conjugate pair (or two real eigenvalues) by the optimal assignment of
// largest total participation (branches.hpp: Hungarian method), so no two pairs carry the same
// mode; the others are aerodynamic and are assigned to stations greedily by participation, two per
// station. Fills mode/dominant/branch/shape/structural/station/participation of `out` (one entry
// per eigenvalue, in the order of the columns of V; real/imag are left as they are).
// not_structural (optional, one per eigenvalue): eigenvalues that may not be structural.
void label_exponents(const Eigen::MatrixXcd& V, int m, int ns, const std::vector<std::string>& labels,
                     const std::vector<double>& station_x, std::vector<AugmentedExponent>& out,
                     const std::vector<bool>* not_structural = nullptr);

// The x0 of the stations of station_aero (label_exponents' station_x), and the aerodynamic
// exponents' station renumbered from label_exponents' 1-based index into `aero` to the model's
// 1-based station (the same for the unsteady model; the typical station for the typical section).
std::vector<double> aero_x(const std::vector<StationAero>& aero);
void renumber_stations(const std::vector<StationAero>& aero, std::vector<AugmentedExponent>& all);

// Sort structural exponents by (mode, -imag) and aerodynamic ones by (station, real) and split.
void split_exponents(const std::vector<AugmentedExponent>& all, std::vector<AugmentedExponent>& structural,
                     std::vector<AugmentedExponent>& aerodynamic);

// Hover with the full linearization: the equilibrium by solve_hover (its frozen-H eigenvalues are
// replaced), H = Q/2 at every station, the (2m + 2ns) matrix S and its eigenvalues labelled.
struct AugmentedHover {
  HoverResult hover;  // equilibrium (converged, y0, ...); hover.S = the augmented matrix
  std::vector<AugmentedExponent> structural, aerodynamic;
};
AugmentedHover solve_hover_full(const BladeModel& model, const Controls& controls, const HoverOptions& options,
                                const std::vector<std::string>& labels);

// Floquet analysis with the full linearization about a converged periodic response (y, H Fourier
// series, H per station), structured: the transition matrix of the 2m + 2ns states from a
// trigonometric table of the blocks (opt.tabulate azimuths, 0: the model at every step), by
// opt.augmented_integrator: `lawson8` (default) or `structured` Lawson RK4 with A0 = the constant 2 x 2 blocks of
// 4.21 and the psi-averaged structural block [0 I; mean Kq] exact and N(psi) = A(psi) - A0 applied
// blockwise (augmented_apply_coupling), error-controlled by Richardson extrapolation
// (floquet_integrator.hpp, opt.augmented_tolerance); `lawson8` is the Lawson form of DOP853 on the
// same split, step-doubling controlled (monodromy_lawson8; apply_exp_A0 caches exp(A0 tau) for every tau
// it is called with); `cvode` CVODE Adams with the right-hand side
// augmented_apply at the tolerance rtol (the reference). Returns false with `failure` set when the
// integration fails or does not reach its error bound, or when fewer than 2m structural exponents
// are resolved (then after tightening the structured integrator's bound by 1e-3, twice at most:
// resolution_limited).
struct AugmentedFloquet {
  Eigen::MatrixXd transition;                  // n x n
  std::vector<AugmentedExponent> structural, aerodynamic;
  // The psi-averaged augmented matrix's (16 azimuths) structural eigenvalues, identified by
  // label_exponents: the physical branches of place_full_on_branches.
  std::vector<FloquetExponent> averaged;
  long model_evaluations = 0, rhs_evaluations = 0;
  int steps = 0;                  // structured integrators: steps of the accepted (finer) pass
  double error_estimate = 0.0;    // structured integrators: their error estimate (relative)
  double time_s = 0.0;
  int column_blocks = 1;          // Lawson-DOP853: the column blocks its passes ran in, one per thread
  std::string failure;
  // false with this set: some structural multipliers are below the integration's resolution (after
  // the structured integrator tightened its bound by up to 1e-6): a lost eigenproblem, not a result.
  bool resolution_limited = false;
};
// rtol: CVODE relative tolerance (integrator cvode: the last one of the quasilinearization; absolute 1e-3 rtol).
bool augmented_floquet(const BladeModel& model, const Controls& c, const FourierSeries& y, const FourierSeries& H,
                       const ResponseOptions& opt, double rtol, const std::vector<std::string>& labels,
                       AugmentedFloquet& out);

// The full linearization's Floquet analysis of a converged response r (solved with opt.floquet
// false: RotorAnalysis::response, hhc::NonlinearPlant): augmented_floquet at the
// quasilinearization's next tolerance (next_rtol), the structural exponents placed on their
// physical branches (place_full_on_branches); r.floquet and r.transition are replaced by the full
// linearization's and its time is added to r.time_total_s. Returns false with r.converged false and
// r.failure set when the integration fails or misses its bound.
bool full_floquet(const BladeModel& model, const Controls& c, const ResponseOptions& opt,
                  const std::vector<std::string>& labels, ResponseResult& r, AugmentedFloquet& out);

}  // namespace hhc::response
