// hhc-verify formulations: implicit vs ordered end to end (docs/ordering.md, "End to end").
#pragma once

#include <string>
#include <vector>

namespace hhc::verify {

struct FormulationsOptions {
  std::string case_file;
  std::vector<double> mu = {0.3};
  std::vector<std::string> aero = {"quasisteady", "unsteady"};
  std::vector<std::string> formulations = {"implicit", "ordered", "ordered-report"};
  bool transfer = false;  // exact HHC transfer matrix and the linear-optimal input per formulation
  // > 0: the product's HHC closed loop per formulation, this many iterations (deterministic global
  // controller after T by 1/3-degree increments; hhc/studies/formulations.hpp).
  int closed_loop = 0;
  std::vector<std::string> closed_loop_formulations;  // empty: every formulation
  bool continuation = false;  // start each trim from the same formulation's trim at the previous mu
  bool json = false;
  std::string expect;     // compare with a recorded file (exit 1 when a value moved by more than its tolerance)
  std::string record;     // write the recorded values to this file
  double expect_tolerance = 2e-3;
};

// Exit code: 0 all converged (and the expectation matched), 1 expectation not matched, 2 bad
// input, 3 a point did not converge (its diagnostics are in the JSON).
int run_formulations(const FormulationsOptions& o);

}  // namespace hhc::verify
