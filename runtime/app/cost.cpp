// Estimated cost of a command (runtime/app/cost.hpp).
#include "cost.hpp"

#include <cmath>

#include <fmt/format.h>

namespace hhc::cli {

// Measured (Release, docs/cases.md "Limits"): soft_inplane.toml, `hhcsim modes` with 100 elements
// 10.3 s and 200 elements 85 s (elements^3); `hhcsim response --mu 0.3 --aero quasisteady` at given
// controls with 6 modes 0.5 s, 12 modes 2.0 s, 24 modes (10 elements) 17 s (modes^2.5).
CostEstimate estimate_cost(int elements, int modes) {
  CostEstimate c;
  c.modes_s = 10.3 * std::pow(elements / 100.0, 3.0);
  c.response_s = 0.5 * std::pow(modes / 6.0, 2.5) + c.modes_s;
  return c;
}

std::optional<std::string> cost_warning(const std::string& command, int elements, int modes) {
  constexpr double kThresholdSeconds = 10.0;
  const CostEstimate c = estimate_cost(elements, modes);
  // modes and trim solve the eigenproblem (the trim's own model is small: 3.7 s for 20 elements and
  // 48 modes); hover and response one periodic response; hhc, hhc-open and run tens of them.
  const bool structure_only = command == "modes" || command == "trim";
  const bool many = command == "hhc" || command == "hhc-open" || command == "run";
  if (c.modes_s < kThresholdSeconds && (structure_only || c.response_s < kThresholdSeconds)) return std::nullopt;
  const std::string per = structure_only ? std::string()
                          : many ? fmt::format(", about {:.0f} s per periodic response (this command runs tens of them)",
                                               c.response_s)
                                 : fmt::format(", about {:.0f} s for the periodic response", c.response_s);
  return fmt::format(
      "hhcsim {}: warning: large discretization ({} elements, {} modes): estimated about {:.0f} s for the modes{} "
      "on the development machine (docs/cases.md \"Limits\"){}",
      command, elements, modes, c.modes_s, per,
      command == "modes" || command == "run" ? "" : "; --verbose shows progress");
}

}  // namespace hhc::cli
