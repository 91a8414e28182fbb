// Hover (section 3.2): static equilibrium by Newton with analytic Jacobians (Eqn 3.6) and the
// eigenvalues of the first-order perturbation system (3.7, 3.15-3.17).
#pragma once

#include <string>
#include <vector>

#include "hhc/response/model.hpp"
#include "hhc/response/periodic.hpp"

namespace hhc::response {

struct HoverOptions {
  double tolerance = 1e-12;  // on the residual norm of 3.6
  int max_iterations = 50;
  JacobianMode jacobian = JacobianMode::analytic;
  double fd_step = 1e-6;
};

struct HoverResult {
  bool converged = false;
  int iterations = 0;
  std::vector<double> residual_history;
  Eigen::VectorXd y0;                         // equilibrium generalized coordinates
  std::vector<FloquetExponent> eigenvalues;   // 3.17 (same record as the Floquet exponents)
  Eigen::MatrixXd S;                          // 3.15
  std::string failure;
};

// Controls: mu is ignored (hover); theta1s, theta1c and HHC must be zero for a constant-coefficient
// problem (checked). The unsteady model's steady H is Q/2 (Eqn 4.64); its perturbation system uses
// the frozen-H linearization like the forward-flight Floquet analysis. The eigenvalues are
// identified by participation (label_exponents: one conjugate pair per vacuum mode, unique branch
// names); weights is unused since then (kept for the callers).
HoverResult solve_hover(const BladeModel& model, const Controls& controls, const HoverOptions& options,
                        const std::vector<std::string>& labels, const std::vector<double>& weights);

}  // namespace hhc::response
