// hhcsim: the simulator's command line. Subcommands register themselves (hhc/cli.hpp).
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "hhc/case.hpp"
#include "hhc/cli.hpp"
#include "hhc_common/cleanup.hpp"
#include "hhc_common/io.hpp"

namespace {
int run(int argc, char** argv);
}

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
  // CLI11 reports an unknown first word only as "A subcommand is required": name it.
  std::string names;
  bool known = false;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    names += (names.empty() ? "" : ", ") + sub->get_name();
    known = known || (argc > 1 && sub->get_name() == argv[1]);
  }
  if (argc > 1 && argv[1][0] != '-' && !known) {
    std::cerr << "hhcsim: error: (command line): unknown subcommand '" << argv[1] << "': expected one of " << names
              << "\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // a malformed command line is bad input
  }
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
