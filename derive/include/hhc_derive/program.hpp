// A staged derivation ("program"): named intermediates defined in order, then outputs.
//
// Each kernel of generated/ is one Program. Intermediates keep the GiNaC expressions small: the
// implicit forms are never expanded (docs/architecture.md). Analytic Jacobians are built stage by
// stage with the chain rule on these named intermediates (forward mode), never by differentiating
// one enormous tree (GiNaC does not memoize derivatives of shared subtrees).
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

namespace hhc::derive {

struct Stage {
  std::string name;  // registry name of the intermediate symbol
  GiNaC::symbol sym;
  GiNaC::ex expr;    // in terms of inputs and earlier stages
  std::string eqn;   // report equation it implements, e.g. "4.45"
};

struct Output {
  std::string name;  // e.g. "P_za"
  GiNaC::ex expr;    // in terms of inputs and stages
  std::string eqn;
  std::string description;
};

struct Program {
  std::string name;         // kernel name, e.g. "aero_unsteady"
  std::string description;  // one line
  std::string derivation;   // C++ function of derive/ that built it
  std::vector<std::string> inputs;      // packing order of in[]
  std::vector<std::string> jac_inputs;  // Jacobian columns (subset of inputs, in this order)
  std::vector<Stage> stages;
  std::vector<Output> outputs;
  bool with_jacobian = true;
  // Stages that are piecewise constant (a sign): their gradient is zero (ordered kernels).
  std::vector<std::string> zero_gradient_stages;

  // Append a stage: registers (or reuses) an intermediate symbol named `name`.
  const GiNaC::symbol& let(const std::string& name, const GiNaC::ex& expr, const std::string& eqn,
                           const std::string& deriv = "");
  void output(const std::string& name, const GiNaC::ex& expr, const std::string& eqn,
              const std::string& what);
  int input_index(const std::string& name) const;  // -1 if absent
};

// The Jacobian program of p: extra stages (partials and gradients, in dependency order) and
// jac[i][j] = d outputs[i] / d jac_inputs[j] as expressions in inputs and stages (p's and extra).
struct JacobianProgram {
  std::vector<Stage> stages;
  std::vector<std::vector<GiNaC::ex>> jac;
};
JacobianProgram build_jacobian(const Program& p);

// Fully substitute the stages into an expression (small programs and tests only: this is the
// expansion the staged form avoids).
GiNaC::ex inline_stages(const GiNaC::ex& e, const std::vector<Stage>& stages);

// Expand and reduce with sin^2 + cos^2 = 1 until stable (an identity, not a truncation).
GiNaC::ex reduce_trig_squares(const GiNaC::ex& e);

// Numerical evaluation of a program at `digits` decimal digits (GiNaC, before lowering).
// inputs: values in p.inputs order. Returns outputs and, when jac != nullptr, the Jacobian
// (row-major, outputs x jac_inputs).
std::vector<GiNaC::numeric> evaluate(const Program& p, const JacobianProgram* jp,
                                     const std::vector<double>& inputs, int digits,
                                     std::vector<GiNaC::numeric>* jac);

}  // namespace hhc::derive
