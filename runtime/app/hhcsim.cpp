// hhcsim: the simulator's command line. Subcommands register themselves (hhc/cli.hpp).
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "hhc/case.hpp"
#include "hhc/cli.hpp"
#include "cost.hpp"
#include "hhc_common/cleanup.hpp"
#include "hhc_common/cli.hpp"
#include "hhc_common/io.hpp"

namespace {
int run(int argc, char** argv);

// Options that would be silently ignored or overridden by another (issue 13): refused, exit 2, naming
// both. Checked after parsing, before any file is read. An option's value is the one it has after
// parsing (given or its default).
struct Conflict {
  const char* sub;
  const char* option;                         // refused when given and `applies` says so
  std::function<bool(CLI::App&)> applies;
  const char* why;
};

bool given(CLI::App& s, const char* name) { return s.get_option(name)->count() > 0; }
std::string value(CLI::App& s, const char* name) {
  CLI::Option* o = s.get_option(name);
  return o->count() ? o->as<std::string>() : o->capture_default_str()->get_default_str();
}

const std::vector<Conflict>& conflicts() {
  static const std::vector<Conflict> rules = {
      {"run", "--mu", [](CLI::App& s) { return given(s, "--quick"); },
       "not with --quick (--quick runs only mu = --hhc-mu with quasisteady aerodynamics)"},
      {"run", "--aero", [](CLI::App& s) { return given(s, "--quick"); },
       "not with --quick (--quick runs only mu = --hhc-mu with quasisteady aerodynamics)"},
      {"response", "--trim", [](CLI::App& s) { return given(s, "--theta0-deg"); },
       "not with --theta0-deg (given controls are used as they are; the trim runs only without them)"},
      {"hover", "--trim", [](CLI::App& s) { return given(s, "--theta0-deg"); },
       "not with --theta0-deg (given controls are used as they are; the trim runs only without them)"},
      {"response", "--trim-model", [](CLI::App& s) { return given(s, "--theta0-deg"); },
       "not with --theta0-deg (given controls are used as they are; the trim runs only without them)"},
      {"response", "--trim-model", [](CLI::App& s) { return value(s, "--trim") != "full"; },
       "only with --trim full (the flap trim has one model, section 3.3.2)"},
      {"hover", "--trim-model", [](CLI::App& s) { return given(s, "--theta0-deg"); },
       "not with --theta0-deg (given controls are used as they are; the trim runs only without them)"},
      {"trim", "--trim-model", [](CLI::App& s) { return value(s, "--method") != "full"; },
       "only with --method full (the flap trim has one model, section 3.3.2)"},
      {"modes", "--stations", [](CLI::App& s) { return !given(s, "--csv"); },
       "only with --csv (the stations of the mode shapes written there)"},
      {"hhc", "--step-iterations", [](CLI::App& s) { return !given(s, "--step-mu"); },
       "only with --step-mu (the iterations after the step)"},
      {"hhc", "--lambda",
       [](CLI::App& s) { return value(s, "--controller") != "cautious" && value(s, "--controller") != "dual"; },
       "only with --controller cautious or dual (lambda_c, lambda_D)"},
      {"hhc", "--mode",
       [](CLI::App& s) {
         const std::string c = value(s, "--controller");
         return (c == "fixed-gain" || c == "lms") && value(s, "--mode") != "local";
       },
       "global only with --controller deterministic, cautious or dual (fixed-gain and lms are local)"},
      {"hhc", "--central-step", [](CLI::App& s) { return value(s, "--transfer") != "central"; },
       "only with --transfer central"},
      {"hhc-open", "--central-step", [](CLI::App& s) { return value(s, "--study") != "transfer"; },
       "only with --study transfer"},
      {"hhc-open", "--exact", [](CLI::App& s) { return value(s, "--study") != "transfer"; },
       "only with --study transfer"},
      {"hhc-open", "--load-step", [](CLI::App& s) { return !given(s, "--exact"); }, "only with --exact"},
      {"hhc-open", "--channel", [](CLI::App& s) { return value(s, "--study") != "phase"; }, "only with --study phase"},
      {"hhc-open", "--phase-step", [](CLI::App& s) { return value(s, "--study") != "phase"; },
       "only with --study phase"},
  };
  return rules;
}

// The estimated cost, warned before anything runs (runtime/app/cost.hpp). The case is read here only
// for its discretization: a case that does not load is left to the command to report.
void warn_cost(CLI::App& app) {
  for (CLI::App* s : app.get_subcommands([](CLI::App*) { return true; })) {
    if (!s->parsed()) continue;
    try {
      const hhc::Case c = hhc::load_case(s->get_option("case")->as<std::string>());
      int elements = c.discretization.elements;
      if (s->get_name() == "modes" && given(*s, "--elements")) elements = s->get_option("--elements")->as<int>();
      if (elements < 2 || elements > 200) return;  // refused by the command itself
      if (const auto w = hhc::cli::cost_warning(s->get_name(), elements, c.discretization.modes))
        std::cerr << *w << "\n";
    } catch (const std::exception&) {
    }
  }
}

std::optional<std::string> conflict(CLI::App& app) {
  for (const Conflict& c : conflicts()) {
    CLI::App* s = app.get_subcommand(c.sub);
    if (s->parsed() && given(*s, c.option) && c.applies(*s))
      return std::string("(command line): ") + c.option + ": " + c.why;
  }
  return std::nullopt;
}
}  // namespace

// Every exit path flushes and checks standard output (a full disk is exit 1, never a cut JSON with 0).
int main(int argc, char** argv) {
  hhc::io::start();
  return hhc::io::exit_with(run(argc, argv), "hhcsim");
}

namespace {
int run(int argc, char** argv) {
  CLI::App app{"hhcsim: aeroelastic simulation of helicopter rotors with higher harmonic control"};
  app.require_subcommand(1);
  hhc::cli::Action action;
  hhc::cli::register_modes(app, action);
  hhc::cli::register_response(app, action);
  hhc::cli::register_hhc(app, action);
  hhc::cli::register_run(app, action);
  // Every floating-point option must be finite: CLI11's Range and PositiveNumber let NaN through.
  const CLI::Validator finite(
      [](std::string& in) {
        double v = 0.0;
        if (CLI::detail::lexical_cast(in, v) && !std::isfinite(v)) return "a finite number, got " + in;
        return std::string();
      },
      "FINITE");  // shown in --help; scripts/gen_cli_doc.py renders it as "finite" in docs/cli.md
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    for (CLI::Option* opt : sub->get_options()) {
      if (opt->get_type_name().rfind("FLOAT", 0) == 0) opt->check(finite);  // "FLOAT" or "FLOAT:<check>"
    }
  }
  hhc::cli_rules::tidy(app);  // flags take no value; range messages in %g form (hhc_common/cli.hpp)
  for (const auto& problem : {hhc::cli_rules::unknown_subcommand(app, argc, argv),
                              hhc::cli_rules::flag_given_value(app, argc, argv),
                              hhc::cli_rules::unknown_option(app, argc, argv)})
    if (problem) {
      std::cerr << "hhcsim: error: " << *problem << "\n";
      return 2;
    }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // a malformed command line is bad input
  }
  if (const auto problem = conflict(app)) {
    std::cerr << "hhcsim: error: " << *problem << "\n";
    return 2;
  }
  warn_cost(app);
  try {
    return action ? action() : 1;
  } catch (const hhc::InputError& e) {
    std::cerr << "hhcsim: error: " << e.what() << "\n";
    return 2;
  } catch (const hhc::io::WriteError& e) {
    std::cerr << "hhcsim: error: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "hhcsim: error: " << e.what() << "\n";
    return 1;
  }
}
}  // namespace
