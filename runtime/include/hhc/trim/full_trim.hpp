// Full propulsive trim (section 3.3.3) and hover trim (3.10-3.14).
//
// The five trim variables (lambda, theta_0, theta_1s, theta_1c, alpha_R) solve Eqns 3.18-3.22,
//   FT1 = C_T + 2 sqrt(mu^2 + lambda^2)(mu tan alpha - lambda)                 (inflow, 3.18)
//   FT2 = C_Mroll                                                               (3.19)
//   FT3 = C_Mpitch - 1/2 mu^2 (f/A) (h/R) cos alpha + (h/R) C_W sin alpha       (3.20)
//   FT4 = C_T cos alpha + C_H sin alpha - C_W                                   (3.21)
//   FT5 = C_T sin alpha - C_H cos alpha - 1/2 mu^2 f/A                          (3.22)
// with the hub moments of 3.19-3.20 in coefficient form, C_M = M / (rho pi R^2 (Omega R)^2 R) =
// Mbar a (c/R) / (pi gamma I_b) for Mbar normalized by m0 Omega^2 l^3 and I_b (docs/trim.md). Each
// evaluation is a converged response of the reduced model of 3.3.3.3 (4 modes, 2 elements, constant
// plus 2 harmonics; modes recomputed when theta_0 changes), solved by Powell's hybrid method
// (Eigen's HybridNonLinearSolver, the MINPACK algorithm that IMSL's ZSPOW also implements).
#pragma once

#include <string>
#include <vector>

#include "hhc/case.hpp"
#include "hhc/response/model.hpp"
#include "hhc/response/model_source.hpp"
#include "hhc/response/periodic.hpp"

namespace hhc::trim {

struct TrimVariables {
  double lambda = 0.0, theta0 = 0.0, theta1s = 0.0, theta1c = 0.0, alpha = 0.0;  // radians
};

struct FullTrimOptions {
  response::ModelOptions model;  // aerodynamics and loads of the trim model
  int elements = 2, modes = 4, harmonics = 2;  // the reduced model of section 3.3.3.3
  double tolerance = 1e-6;       // on the residual norm scaled by C_W
  int max_evaluations = 60;
  double inner_tolerance = 1e-9;   // convergence norm of each response (1e-4 of the FD step of the Jacobian)
  bool verbose = false;
};

struct FullTrimResult {
  bool converged = false;
  double mu = 0.0;
  TrimVariables x;
  std::vector<double> residuals;  // FT1..FT5 / C_W
  double residual_norm = 0.0;     // of the scaled residuals
  int response_evaluations = 0;
  std::vector<double> residual_history;
  double CT = 0.0, CH = 0.0, CP = 0.0;
  std::string failure;
};

// The controls of trimmed variables at advance ratio mu: lambda, theta_0, theta_1s, theta_1c, no HHC,
// the HHC frequency N_b/rev. The one place trim variables become controls (src/trim/controls.cpp).
response::Controls trimmed_controls(const TrimVariables& x, double mu, int blades);

// rotor: the modes and models of the tuned rotor (hhc::analysis::RotorAnalysis); each evaluation
// asks it for the reduced model at the current theta_0.
FullTrimResult full_trim(const response::ModelSource& rotor, double mu, const FullTrimOptions& o,
                         const TrimVariables* start = nullptr);

// Hover trim (3.10-3.14): the collective for which the thrust equals the weight, with lambda from
// momentum theory, lambda = sqrt(C_T / 2).
FullTrimResult hover_trim(const response::ModelSource& rotor, const FullTrimOptions& o);

}  // namespace hhc::trim
