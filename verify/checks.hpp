// The checks of hhc-verify (docs/architecture.md: Data flow, Validation ladder).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hhc::verify {

struct Check {
  std::string name;
  bool passed = false;
  double max_relative_error = 0.0;
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
};

struct Options {
  int samples = 2000;
  unsigned seed = 20261214;
  double tolerance = -1.0;  // < 0: the check's default
  std::string only;         // run one kernel only
  bool terms = false;       // report-equations: list the rule-classified terms too
  bool accept_open = false; // report-equations: pass with the listed open (unexplained) differences
};

// Every generated Jacobian against Ceres numerical differentiation (GradientChecker).
std::vector<Check> check_jacobians(const Options& o);
// Every generated kernel (and Jacobian) against its program evaluated by GiNaC at 32 digits.
std::vector<Check> check_consistency(const Options& o);
// The derived implicit velocities against the transcribed 4.44-4.47, symbolically.
std::vector<Check> check_velocities(const Options& o);
// Ordered kernels vs implicit under the ordering scaling: fitted exponents vs predicted (4.2).
std::vector<Check> check_ordering(const Options& o);
// Ordered loads vs the printed 4.53-4.55 and 5.29-5.34, term by term, differences explained.
std::vector<Check> check_report_equations(const Options& o);
// Numerical fingerprints of every derived expression vs verify/fingerprints/ (update: rewrite them).
std::vector<Check> check_fingerprints(const Options& o, bool update);

}  // namespace hhc::verify
