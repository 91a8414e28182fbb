// Full propulsive trim (section 3.3.3) and hover trim (3.10-3.14).
//
// The five trim variables (lambda, theta_0, theta_1s, theta_1c, alpha_R) solve Eqns 3.18-3.22,
//   FT1 = C_T + 2 sqrt(mu^2 + lambda^2)(mu tan alpha - lambda)                 (inflow, 3.18)
//   FT2 = C_Mroll                                                               (3.19)
//   FT3 = C_Mpitch - 1/2 mu^2 (f/A) (h/R) cos alpha + (h/R) C_W sin alpha       (3.20)
//   FT4 = C_T cos alpha + C_H sin alpha - C_W                                   (3.21)
//   FT5 = C_T sin alpha - C_H cos alpha - 1/2 mu^2 f/A                          (3.22)
// with the hub moments of 3.19-3.20 in coefficient form, C_M = M / (rho pi R^2 (Omega R)^2 R) =
// Mbar a (c/R) / (pi gamma I_b) for Mbar normalized by m0 Omega^2 l^3 and I_b (docs/trim.md).
//
// Two trim models (docs/trim.md, "Trim model"):
//  - TrimModel::reported (default): each evaluation is a converged response (norm <= 1e-9) of the
//    model that is then reported -- the case's elements, modes and harmonics (or those given), the
//    chosen aerodynamics, loads and reverse-flow options, the response options of the caller -- and
//    its mean hub loads with the reported quadrature. Convergence is decided on these residuals only.
//    A reduced model (2 elements, 2 harmonics, at least 4 modes and always the lowest lag, flap and
//    torsion modes) only accelerates: its Powell trim is the starting point and its Jacobian the
//    first Broyden matrix of the quasi-Newton iteration on the reported model.
//  - TrimModel::reduced: the report's trim model of section 3.3.3.3 (4 modes, 2 elements, constant
//    plus 2 harmonics), solved by Powell's hybrid method (Eigen's HybridNonLinearSolver, the MINPACK
//    algorithm that IMSL's ZSPOW also implements). Its controls do not trim the reported model.
// In both, the modes are recomputed when theta_0 changes (section 3.3.3.4, step 2).
#pragma once

#include <string>
#include <vector>

#include "hhc/case.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "hhc/response/hover.hpp"
#include "hhc/response/model.hpp"
#include "hhc/response/model_source.hpp"
#include "hhc/response/periodic.hpp"

namespace hhc::trim {

struct TrimVariables {
  double lambda = 0.0, theta0 = 0.0, theta1s = 0.0, theta1c = 0.0, alpha = 0.0;  // radians
};

enum class TrimModel { reported, reduced };
const char* to_string(TrimModel m);

// How the reported-model trim is solved (docs/trim.md, "Trim algorithms"):
//  - quasi_newton: the reduced-model accelerator (Powell), then Broyden on the reported model with
//    forward-difference Jacobians of whole converged responses (any periodic solver);
//  - newton_hb: Newton on the trim variables with the exact sensitivity of the harmonic-balance
//    solution, dY/du = -R_Y^-1 R_u (R_Y the analytic harmonic-balance Jacobian, R_u by differences of
//    the collocation residual at fixed Y, the modes recomputed for theta_0), and the trim Jacobian
//    dF/du = F_Y dY/du + F_u by directional differences of the reported model's hub loads; each
//    iterate a warm-started harmonic-balance solve (quasisteady and unsteady aerodynamics);
//  - automatic: newton_hb when the response solver is harmonic balance, quasi_newton otherwise.
enum class TrimAlgorithm { automatic, quasi_newton, newton_hb };
const char* to_string(TrimAlgorithm a);

// The accelerator of the quasi-Newton trim (docs/trim.md, "Trim algorithms"): its solution starts the
// Broyden iteration on the reported model and its trim Jacobian is the first Broyden matrix.
//  - harmonic_balance (default): the newton_hb trim of the same reported model with harmonic-balance
//    responses (the reduced accelerator instead when it is not available -- typical-section
//    aerodynamics -- or does not converge);
//  - reduced: Powell on the reduced model of section 3.3.3.3 with the lowest lag, flap and torsion modes.
enum class TrimAccelerator { harmonic_balance, reduced };

struct FullTrimOptions {
  response::ModelOptions model;  // aerodynamics and loads of the trim model (= the reported model's)
  TrimModel trim_model = TrimModel::reported;
  // The reported model: 0 takes the case's [discretization] value.
  int elements = 0, modes = 0, harmonics = 0;
  // Response options of the reported model (tabulation, Jacobian, H predictor, ...); tolerance and
  // Floquet are overridden (inner_tolerance, no Floquet) inside the trim.
  response::ResponseOptions response;
  // Hub loads of the reported response: 0 the stations of the equations of motion; 16 the report's
  // Eqn 5.45 (`--hub-quadrature report16`); azimuth points as compute_hub_loads' default.
  int hub_span_gauss_points = 0;
  // The reduced model of section 3.3.3.3 (TrimModel::reduced; and the accelerator of the reported trim).
  int reduced_elements = 2, reduced_modes = 4, reduced_harmonics = 2;
  double tolerance = 1e-6;       // on the residual norm scaled by C_W (each residual is then < 1e-6)
  int max_evaluations = 60;      // responses of the trim model (reduced Powell, or reported quasi-Newton)
  // Convergence norm of each response (Eqn 3.38): 1e-4 of the finite-difference step of the
  // Jacobian (1e-5), and 1e-3 of the trim tolerance, so that the residuals of the converged response
  // are those of the trim to ~1e-9.
  double inner_tolerance = 1e-9;
  TrimAlgorithm algorithm = TrimAlgorithm::automatic;  // reported-model trim only
  TrimAccelerator accelerator = TrimAccelerator::harmonic_balance;  // quasi_newton only
  // newton_hb: azimuths of the hub loads in the directional differences of the trim Jacobian
  // (rounded up to a multiple of N_b; 0: the reported quadrature). Only the Jacobian: every residual
  // that decides a step or convergence uses the reported quadrature (docs/trim.md).
  int jacobian_hub_azimuths = 16;
  bool verbose = false;
  // Pitch inputs held fixed while the rotor is trimmed (re-trim with HHC / IBC, beyond the report;
  // radians, the HHC at N_b/rev). Zero: the report's trim.
  control::SineCosineInput hhc;
  control::IbcInput ibc;
};

struct FullTrimResult {
  bool converged = false;
  double mu = 0.0;
  TrimModel trim_model = TrimModel::reported;
  std::string model_label;        // e.g. "reported model: 5 elements, 6 modes, 5 harmonics"
  TrimVariables x;
  std::vector<double> residuals;  // FT1..FT5 / C_W of the trim model at x
  double residual_norm = 0.0;     // of the scaled residuals
  int response_evaluations = 0;   // responses of the trim model (reported or reduced)
  int accelerator_evaluations = 0;  // responses of the accelerator (quasi-Newton trim)
  // quasi_newton: the accelerator that started the Broyden iteration: "newton-hb", "reduced" or
  // "none" (none converged: from the start point with a reported-model Jacobian); else empty.
  std::string accelerator;
  int jacobian_refreshes = 0;     // finite-difference Jacobians of the reported model (reported trim)
  std::vector<double> residual_history;  // residual norms of the trim model's accepted iterates
  double CT = 0.0, CH = 0.0, CP = 0.0;
  response::FourierSeries y;      // the trim model's response at x (a warm start for the reported response)
  double time_accelerator_s = 0.0, time_reported_s = 0.0;
  std::string failure;
  // Non-empty when the trim from momentum theory failed and this trim was reached by continuation
  // in mu: the advance ratios trimmed in turn (the last is mu); the evaluations count all of them.
  std::vector<double> continuation;
  // The algorithm that ran (quasi_newton or newton_hb; the reduced trim: quasi_newton, i.e. Powell).
  TrimAlgorithm algorithm = TrimAlgorithm::quasi_newton;
  // newton_hb: Newton iterations (trim Jacobians), hub-load evaluations, and the trim Jacobian
  // dF/du (5 x 5, variables in the order lambda, theta0, theta1s, theta1c, alpha) of the last one.
  int newton_iterations = 0;
  int hub_load_evaluations = 0;
  Eigen::MatrixXd jacobian;
  // newton_hb: time in the harmonic-balance solves, the hub loads, and the sensitivity (R_Y, R_u,
  // the modes at theta_0 + h) -- the parts of time_reported_s.
  double time_solves_s = 0.0, time_hub_loads_s = 0.0, time_sensitivity_s = 0.0;
};

// The controls of trimmed variables at advance ratio mu: lambda, theta_0, theta_1s, theta_1c, no HHC,
// the HHC frequency N_b/rev. The one place trim variables become controls (src/trim/controls.cpp).
response::Controls trimmed_controls(const TrimVariables& x, double mu, int blades);

// rotor: the modes and models of the tuned rotor (hhc::analysis::RotorAnalysis); each evaluation
// asks it for the trim model (reported, or the reduced accelerator) at the current theta_0.
// Without `start`: from momentum theory and, if that fails at mu > 0.05, again by continuation in
// mu in steps of 0.05 from mu - 0.15 (each trim started from the previous; FullTrimResult::continuation).
FullTrimResult full_trim(const response::ModelSource& rotor, double mu, const FullTrimOptions& o,
                         const TrimVariables* start = nullptr);

// The trim Jacobian dF/du (5 x 5, variables lambda, theta0, theta1s, theta1c, alpha) of the
// reported model at x by the sensitivity of its harmonic-balance solution (what TrimAlgorithm::newton_hb
// uses): a converged harmonic-balance response at x (from zero), then R_Y, R_u and the directional
// differences of the loads. f: the scaled residuals at x. False (and failure) when the response
// does not converge.
bool trim_jacobian_hb(const response::ModelSource& rotor, double mu, const FullTrimOptions& o, const TrimVariables& x,
                      Eigen::MatrixXd& J, Eigen::VectorXd* f = nullptr, std::string* failure = nullptr);

// FT1..FT5 / C_W (Eqns 3.18-3.22) of given hub loads at trim variables x.
std::vector<double> trim_residuals(const Case& c, double mu, const TrimVariables& x, const hubloads::HubLoads& h);

// Hub loads of a hover equilibrium (a constant response y0), by the same force integration as the
// forward-flight response (compute_hub_loads).
hubloads::HubLoads hover_hub_loads(const Case& c, const response::BladeModel& model, const response::Controls& ctl,
                                   const Eigen::VectorXd& y0);

// Hover trim (3.10-3.14) on the hover model that `hhcsim hover` reports (the case's elements and
// modes, the constant-coefficient equilibrium of solve_hover, asked of `rotor`): lambda = sqrt(C_W / 2)
// from momentum theory (3.18 at mu = 0 with C_T = C_W), theta_0 by secant iteration on
// C_T(theta_0) = C_W (3.21); the cyclic, alpha, the hub moments and the in-plane force are zero by
// symmetry. Converged when every scaled residual of the reported equilibrium's loads is below
// o.tolerance.
FullTrimResult hover_trim(const response::ModelSource& rotor, const FullTrimOptions& o);

}  // namespace hhc::trim
