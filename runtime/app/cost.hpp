// The estimated cost of an hhcsim command from the case's discretization (docs/cases.md "Limits"),
// warned on stderr above a threshold before anything runs. The model is fitted to measurements on the
// development machine (docs/cases.md): the modes' eigenproblem grows as elements^3, a periodic
// response as modes^2.5; the harmonics (1-50) do not change the cost measurably.
#pragma once

#include <optional>
#include <string>

namespace hhc::cli {

struct CostEstimate {
  double modes_s = 0.0;     // the structural eigenproblem (every command computes it once)
  double response_s = 0.0;  // one periodic response, the modes included (hhc, hhc-open, run: tens of them)
};

CostEstimate estimate_cost(int elements, int modes);

// The warning for `command` (nullopt below the threshold: the eigenproblem, or for the commands that
// run periodic responses one response, estimated above 10 s).
std::optional<std::string> cost_warning(const std::string& command, int elements, int modes);

}  // namespace hhc::cli
