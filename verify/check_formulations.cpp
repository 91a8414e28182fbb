// hhc-verify formulations CASE: the end-to-end effect of the ordered kernels (docs/ordering.md,
// "End to end"). For each aerodynamic model, advance ratio and formulation (the `--loads` variants
// of hhcsim: implicit, ordered, ordered-report, and the attribution variants of docs/ordering.md)
// the rotor is trimmed with that formulation (full propulsive trim, section 3.3.3), its periodic
// response solved (section 3.4) with Floquet exponents, the six N_b/rev hub loads integrated
// (chapter V) and, with --transfer, the exact HHC transfer matrix T (section 8.4) and the
// linear-optimal HHC input -T^+ Z_0 computed, with --closed-loop N the product's HHC closed loop
// (deterministic global controller) run on each formulation's nonlinear plant. Everything is reported
// side by side with its difference to the implicit formulation of the same model and advance ratio.
// The comparison itself is library code (hhc/studies/formulations.hpp, shared with `hhcsim run
// --formulations`); this file adds the recorded expectations (--expect, --record) and the output.
#include "check_formulations.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/studies/formulations.hpp"
#include "hhc_common/io.hpp"
#include "hhc_common/read.hpp"

namespace hhc::verify {

using json = nlohmann::ordered_json;

int run_formulations(const FormulationsOptions& o) {
  Case c;
  try {
    c = load_case(o.case_file);
  } catch (const InputError& e) {
    std::cerr << "hhc-verify: error: " << e.what() << "\n";
    return 2;
  }
  studies::FormulationsPlan plan;
  plan.mu = o.mu;
  plan.aero = o.aero;
  plan.formulations = o.formulations;
  plan.transfer = o.transfer;
  plan.closed_loop = o.closed_loop;
  plan.closed_loop_formulations = o.closed_loop_formulations;
  plan.continuation = o.continuation;
  try {
    studies::check_plan(plan);
  } catch (const std::invalid_argument& e) {
    std::cerr << "hhc-verify: error: --formulations: " << e.what() << "\n";
    return 2;
  }
  json expect;
  if (!o.expect.empty()) {
    std::string text;
    if (const auto expected = io::read_regular_file(o.expect, io::kInputLimitBytes, &text)) {
      std::cerr << "hhc-verify: error: cannot read --expect file " << o.expect << ": expected " << *expected << "\n";
      return 2;
    }
    try {
      expect = json::parse(text);
    } catch (const json::parse_error& e) {
      std::cerr << "hhc-verify: error: " << o.expect << ": malformed JSON: " << e.what() << "\n";
      return 2;
    }
    if (!expect.contains("values") || !expect["values"].is_object()) {
      std::cerr << "hhc-verify: error: " << o.expect << ": key 'values': expected an object of recorded values\n";
      return 2;
    }
  }
  std::unique_ptr<analysis::RotorAnalysis> rotor;
  try {
    rotor = std::make_unique<analysis::RotorAnalysis>(c);
  } catch (const InputError& e) {
    std::cerr << "hhc-verify: error: " << e.what() << "\n";
    return 2;
  }
  studies::FormulationsProgress progress;
  progress.start = [](const std::string& aero, double mu, const std::string& f) {
    std::cerr << fmt::format("hhc-verify formulations: {} mu {:g} {} ...\n", aero, mu, f);
  };
  progress.done = [](const std::string& aero, double mu, const std::string& f, bool converged, const std::string& stage,
                     double seconds) {
    std::cerr << fmt::format("hhc-verify formulations: {} mu {:g} {}: {} ({:.1f} s)\n", aero, mu, f,
                             converged ? "converged" : "NOT CONVERGED (" + stage + ")", seconds);
  };
  json out = studies::compare_formulations(*rotor, o.case_file, plan, progress);
  const bool all_converged = out["converged"].get<bool>();
  std::map<std::string, double> values;
  for (const auto& pj : out["points"])
    for (const auto& [k, v] : studies::formulation_summary_values(pj)) values[k] = v;
  bool passed = true;
  if (!o.expect.empty()) {
    // Compare with the recorded values: |now - recorded| <= tolerance (absolute, in the value's
    // units: relative differences, degrees, per rev).
    const double tol = expect.value("tolerance", o.expect_tolerance);
    json cmp = json::array();
    int compared = 0;
    for (const auto& [k, v] : expect["values"].items()) {
      auto it = values.find(k);
      if (it == values.end()) {
        cmp.push_back({{"key", k}, {"recorded", v}, {"now", nullptr}, {"passed", false}});
        passed = false;
        continue;
      }
      ++compared;
      const bool ok = std::fabs(it->second - v.get<double>()) <= tol;
      if (!ok) {
        cmp.push_back({{"key", k}, {"recorded", v}, {"now", it->second}, {"passed", false}});
        std::cerr << fmt::format("hhc-verify formulations: FAIL {}: recorded {:.6g}, now {:.6g} (tolerance {:g})\n", k,
                                 v.get<double>(), it->second, tol);
      }
      passed = passed && ok;
    }
    out["expectation"] = {{"file", o.expect}, {"tolerance", tol}, {"compared", compared}, {"failures", cmp}};
  }
  if (!o.record.empty() && all_converged) {
    // Written to a temporary name and renamed when complete (nothing half-written); not written at
    // all when a point did not converge (a recorded expectation is always of converged solutions).
    json rec = {{"case", o.case_file}, {"mu", o.mu}, {"aero", o.aero}, {"formulations", o.formulations},
                {"transfer", o.transfer}, {"closed_loop", o.closed_loop}, {"tolerance", o.expect_tolerance}, {"values", values}};
    io::write_file_atomically(o.record, rec.dump(2) + "\n");  // WriteError: exit 2 (path) or 1 (device)
  } else if (!o.record.empty()) {
    std::cerr << "hhc-verify formulations: --record file not written: some points did not converge\n";
  }
  out["converged"] = all_converged;
  out["passed"] = passed && all_converged;
  if (o.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << studies::formulations_table(out);
  }
  std::cerr << "hhc-verify formulations: " << (all_converged ? "all converged" : "some points did NOT converge")
            << (o.expect.empty() ? "" : passed ? "; recorded expectation matched" : "; recorded expectation NOT matched")
            << "\n";
  if (!all_converged) return 3;
  return passed ? 0 : 1;
}

}  // namespace hhc::verify
