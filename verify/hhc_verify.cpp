// hhc-verify: the checks users run after a model change (docs/architecture.md, docs/contracts.md).
//
//   hhc-verify list [--json]
//   hhc-verify eval KERNEL --input FILE.json
//   hhc-verify formulations CASE [--mu LIST] [--aero LIST] [--formulations LIST] [--transfer]
//       [--closed-loop N [--closed-loop-formulations LIST]] [--json]
//              [--expect FILE] [--record FILE]
//   hhc-verify jacobians|consistency|ordering [--json] [--samples N] [--seed S] [--tolerance T] [--kernel K]
//   hhc-verify velocities [--json];  report-equations [--json] [--kernel K] [--terms] [--accept-open]
//   hhc-verify fingerprints [--json] [--tolerance T] [--kernel K] [--update]
//
// Exit codes: 0 all checks passed; 1 a check failed (or an internal error); 2 bad input (unknown
// kernel, malformed or incomplete JSON, unknown option). JSON goes to stdout, logs to stderr.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "check_formulations.hpp"
#include "checks.hpp"
#include "eval.hpp"
#include "hhc_common/cleanup.hpp"
#include "hhc_common/cli.hpp"
#include "hhc_common/io.hpp"
#include "hhc_common/read.hpp"
#include "generated/kernels.hpp"

using json = nlohmann::ordered_json;
namespace hk = hhc::kernels;

namespace {

int bad_input(const std::string& msg) {
  std::cerr << "hhc-verify: error: " << msg << "\n";
  return 2;
}

int cmd_list(bool as_json) {
  json j;
  j["kernels"] = json::array();
  for (int i = 0; i < hk::kernel_count(); ++i) {
    const auto& k = hk::kernel(i);
    json e;
    e["name"] = k.name;
    e["description"] = k.description;
    e["inputs"] = std::vector<std::string>(k.in_names, k.in_names + k.n_in);
    e["outputs"] = std::vector<std::string>(k.out_names, k.out_names + k.n_out);
    std::vector<std::string> cols;
    for (int c = 0; c < k.n_jac; ++c) cols.push_back(k.in_names[k.jac_cols[c]]);
    e["jacobian_columns"] = cols;
    e["ops_load"] = k.ops_load;
    e["ops_load_and_jacobian"] = k.ops_total;
    j["kernels"].push_back(e);
    if (!as_json) {
      std::cout << k.name << ": " << k.description << "\n  inputs (" << k.n_in << "):";
      for (int c = 0; c < k.n_in; ++c) std::cout << " " << k.in_names[c];
      std::cout << "\n  outputs (" << k.n_out << "):";
      for (int c = 0; c < k.n_out; ++c) std::cout << " " << k.out_names[c];
      std::cout << "\n  Jacobian columns (" << k.n_jac << "):";
      for (const auto& s : cols) std::cout << " " << s;
      std::cout << "\n  operations: " << k.ops_load << " (loads), " << k.ops_total << " (loads + Jacobian)\n";
    }
  }
  if (as_json) std::cout << j.dump(2) << "\n";
  return 0;
}

int cmd_eval(const std::string& kernel, const std::string& file) {
  if (!hk::find_kernel(kernel)) return bad_input("unknown kernel '" + kernel + "' (see `hhc-verify list`)");
  // A regular file of at most 1 MiB: a folder, FIFO or device is refused without blocking.
  std::string text;
  if (const auto expected = hhc::io::read_regular_file(file, hhc::io::kInputLimitBytes, &text))
    return bad_input("cannot read input file " + file + ": expected " + *expected);
  const hhc::verify::EvalOutcome o = hhc::verify::eval_kernel_json(kernel, file, text);
  if (o.exit_code != 0) return o.exit_code == 2 ? bad_input(o.error) : o.exit_code;
  std::cout << o.output;
  return 0;
}

int report(const std::string& what, const std::vector<hhc::verify::Check>& checks, bool as_json,
           const std::string& only) {
  // --kernel K for a check that has nothing to check in K: a request that cannot be honoured, not a
  // failed check (it would otherwise be "FAILED (0 checks)", exit 1).
  if (checks.empty() && !only.empty())
    return bad_input("--kernel " + only + ": hhc-verify " + what + " has no check for this kernel");
  bool all = !checks.empty();
  json j;
  j["check"] = what;
  j["checks"] = json::array();
  for (const auto& c : checks) {
    all = all && c.passed;
    json e;
    e["name"] = c.name;
    e["passed"] = c.passed;
    e["max_relative_error"] = std::isfinite(c.max_relative_error) ? json(c.max_relative_error) : json("inf");
    for (const auto& [key, val] : c.extra.items()) e[key] = val;
    j["checks"].push_back(e);
    if (!as_json) {
      std::cerr << (c.passed ? "PASS " : "FAIL ") << c.name << "  max scaled error " << c.max_relative_error;
      for (const auto& [key, val] : c.extra.items())
        if (val.is_primitive()) std::cerr << "  " << key << "=" << val.dump();
      std::cerr << "\n";
    }
  }
  j["passed"] = all;
  if (as_json) std::cout << j.dump(2) << "\n";
  std::cerr << "hhc-verify " << what << ": " << (all ? "all checks passed" : "FAILED") << " ("
            << checks.size() << " checks)\n";
  return all ? 0 : 1;
}

int run(int argc, char** argv);

}  // namespace

// Every exit path flushes and checks standard output (a full disk is exit 1, never a cut JSON with 0).
int main(int argc, char** argv) {
  hhc::io::start();
  return hhc::io::exit_with(run(argc, argv), "hhc-verify");
}

namespace {

int run(int argc, char** argv) {
  CLI::App app{"hhc-verify: check the generated kernels and Jacobians against their sources"};
  app.require_subcommand(1);
  bool as_json = false;
  hhc::verify::Options opt;
  auto* list = app.add_subcommand("list", "every kernel with its input and output names");
  list->add_flag("--json", as_json, "JSON to stdout");
  std::string kernel, input;
  auto* eval = app.add_subcommand("eval", "evaluate one kernel and its Jacobian at named inputs");
  eval->add_option("KERNEL", kernel, "kernel name")->required();
  eval->add_option("--input", input, "JSON file of named inputs")->required();
  // Each check gets only the options it uses (an option a check would ignore is refused by the parser
  // instead of silently doing nothing: velocities is symbolic, report-equations term by term).
  enum Use { kSamples = 1, kSeed = 2, kTolerance = 4, kKernel = 8 };
  auto add_common = [&](CLI::App* s, int use) {
    s->add_flag("--json", as_json, "JSON to stdout (keys: checks[] {name, passed, max_relative_error})");
    if (use & kSamples)
      s->add_option("--samples", opt.samples, "number of seeded random states per kernel")->check(CLI::PositiveNumber);
    if (use & kSeed) s->add_option("--seed", opt.seed, "random seed");
    if (use & kTolerance)
      s->add_option("--tolerance", opt.tolerance, "override the check's tolerance (a finite number > 0)")
          ->check(CLI::Validator(
              [](std::string& in) {
                double v = 0.0;
                if (!CLI::detail::lexical_cast(in, v) || !std::isfinite(v) || !(v > 0.0))
                  return "a finite number > 0, got " + in;
                return std::string();
              },
              "FINITE > 0"));
    if (use & kKernel) s->add_option("--kernel", opt.only, "check one kernel only");
  };
  auto* jac = app.add_subcommand("jacobians", "generated Jacobians vs Ceres numerical differentiation");
  auto* con = app.add_subcommand("consistency", "generated kernels vs GiNaC evaluation at 32 digits");
  auto* vel = app.add_subcommand("velocities", "derived velocities vs the printed Eqns 4.44-4.47");
  auto* ord = app.add_subcommand("ordering", "ordered vs implicit kernels: difference exponents under the ordering scaling");
  auto* req = app.add_subcommand("report-equations", "ordered loads vs the printed Eqns 4.53-4.55, 5.29-5.34, term by term");
  req->add_flag("--terms", opt.terms, "also list the terms the report drops or keeps by its rule");
  req->add_flag("--accept-open", opt.accept_open,
                "pass when the only unexplained differences are exactly the listed open ones (regression mode)");
  auto* fpr = app.add_subcommand("fingerprints", "40-digit values of every derived expression vs verify/fingerprints/");
  bool update = false;
  fpr->add_flag("--update", update, "rewrite verify/fingerprints/ (commit it with the reason for the change)");
  const int all = kSamples | kSeed | kTolerance | kKernel;
  for (auto* s : {jac, con, ord}) add_common(s, all);
  add_common(vel, 0);
  add_common(req, kKernel);
  add_common(fpr, kTolerance | kKernel);
  hhc::verify::FormulationsOptions fopt;
  auto* frm = app.add_subcommand(
      "formulations", "implicit vs ordered end to end: trims, Floquet, N_b/rev hub loads, T of one case side by side");
  frm->add_option("case", fopt.case_file, "case file (TOML)")->required();
  frm->add_option("--mu", fopt.mu, "advance ratios (default 0.3)")->expected(1, 20)->check(CLI::Range(0.0, 0.99));
  frm->add_option("--aero", fopt.aero, "aerodynamic models (default quasisteady unsteady)")
      ->expected(1, 2)
      ->check(CLI::IsMember({"quasisteady", "unsteady"}));
  frm->add_option("--formulations", fopt.formulations,
                  "formulations (default implicit ordered ordered-report; implicit is the reference and is added "
                  "when missing; docs/ordering.md lists the attribution ones)")
      ->expected(1, 40);
  frm->add_flag("--continuation", fopt.continuation,
                "start each trim from the same formulation's converged trim at the previous --mu (default: momentum theory)");
  frm->add_flag("--transfer", fopt.transfer, "also the exact HHC transfer matrix and the linear-optimal HHC input");
  frm->add_option("--closed-loop", fopt.closed_loop,
                  "also the HHC closed loop per formulation with N iterations (T by 1/3-deg increments, then the "
                  "deterministic global controller, as hhcsim hhc --controller deterministic runs it)")
      ->check(CLI::Range(1, 50));
  frm->add_option("--closed-loop-formulations", fopt.closed_loop_formulations,
                  "the formulations that run the closed loop (default: all; implicit is added when missing)")
      ->expected(1, 40);
  frm->add_flag("--json", fopt.json, "JSON to stdout (keys: points[] {aero, mu, formulation, converged, trim, floquet, "
                                     "hub_loads, transfer, closed_loop, relative_to_implicit}, passed)");
  frm->add_option("--expect", fopt.expect, "recorded values to compare with (exit 1 when one moved by more than the "
                                           "file's tolerance)");
  frm->add_option("--record", fopt.record, "write the values --expect compares to this file");
  frm->add_option("--expect-tolerance", fopt.expect_tolerance,
                  "tolerance recorded by --record (absolute, in each value's units; default 2e-3)")
      ->check(CLI::PositiveNumber);
  hhc::cli_rules::tidy(app);  // flags take no value; range messages in %g form (hhc_common/cli.hpp)
  if (const auto unknown = hhc::cli_rules::unknown_subcommand(app, argc, argv)) return bad_input(*unknown);
  if (const auto flag = hhc::cli_rules::flag_given_value(app, argc, argv)) return bad_input(*flag);
  if (const auto word = hhc::cli_rules::unknown_option(app, argc, argv)) return bad_input(*word);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (!opt.only.empty() && !hk::find_kernel(opt.only)) return bad_input("unknown kernel '" + opt.only + "'");
  try {
    if (*list) return cmd_list(as_json);
    if (*eval) return cmd_eval(kernel, input);
    if (*jac) return report("jacobians", hhc::verify::check_jacobians(opt), as_json, opt.only);
    if (*con) return report("consistency", hhc::verify::check_consistency(opt), as_json, opt.only);
    if (*vel) return report("velocities", hhc::verify::check_velocities(opt), as_json, opt.only);
    if (*ord) return report("ordering", hhc::verify::check_ordering(opt), as_json, opt.only);
    if (*req) return report("report-equations", hhc::verify::check_report_equations(opt), as_json, opt.only);
    if (*fpr) return report("fingerprints", hhc::verify::check_fingerprints(opt, update), as_json, opt.only);
    if (*frm) {
      if (std::find(fopt.formulations.begin(), fopt.formulations.end(), "implicit") == fopt.formulations.end())
        fopt.formulations.insert(fopt.formulations.begin(), "implicit");
      auto& cf = fopt.closed_loop_formulations;
      if (!cf.empty() && std::find(cf.begin(), cf.end(), "implicit") == cf.end()) cf.insert(cf.begin(), "implicit");
      return hhc::verify::run_formulations(fopt);
    }
  } catch (const hhc::io::WriteError& e) {
    std::cerr << "hhc-verify: error: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "hhc-verify: internal error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}

}  // namespace
