// Command-line rules shared by hhcsim, hhc-verify and hhc-derive (docs/robustness.md, issue 13).
// Header-only: only the three tools, which link CLI11, include it (common/ itself does not).
//
//   tidy(app): after every option is registered,
//     - a flag takes no value: `--check=2`, `--json=0` are refused (CLI11 would read them as a count or
//       as false), only `--flag` and `--flag=true` are accepted;
//     - range messages give the bounds and the offending value in %g form ("expected a number > 0,
//       got -1") instead of CLI11's std::to_string of the bounds (PositiveNumber printed DBL_MAX as a
//       310-digit number).
//   flag_given_value(app, argc, argv): the message for `--flag=VALUE`, naming the flag.
//   unknown_subcommand(app, argc, argv): the message for a first word that is not a subcommand.
//   unknown_option(app, argc, argv): the message for a word that looks like an option but is none of
//     the (sub)command's, e.g. `---json` or `--bogus` before a positional argument (CLI11 would take
//     it as the positional and then complain about a different word: "--input is required").
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

namespace hhc::cli_rules {

inline std::string shown(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// What a validator expects, in words, from its name or CLI11's description ("FLOAT in [0 - 1]").
inline std::string expectation(const CLI::Validator& v) {
  // (CLI11 2.1 passes the name of PositiveNumber/NonNegativeNumber as their description.)
  const std::string d = v.get_description();
  if (d == "POSITIVE" || v.get_name() == "POSITIVE") return "a number > 0";
  if (d == "NONNEGATIVE" || v.get_name() == "NONNEGATIVE") return "a number >= 0";
  const auto in = d.find(" in [");
  const auto dash = d.find(" - ", in == std::string::npos ? 0 : in);
  if (in == std::string::npos || dash == std::string::npos || d.back() != ']') return std::string();
  const std::string type = d.substr(0, in);
  const std::string lo = d.substr(in + 5, dash - in - 5), hi = d.substr(dash + 3, d.size() - dash - 4);
  return std::string(type == "INT" || type == "UINT" ? "an integer" : "a number") + " in [" + lo + ", " + hi + "]";
}

inline void tidy_option(CLI::Option* opt) {
  if (opt->get_expected_max() == 0) {  // a flag (CLI11 add_flag: expected(0))
    opt->disable_flag_override();
    return;
  }
  for (int i = 0;; ++i) {
    CLI::Validator* v = nullptr;
    try {
      v = opt->get_validator(i);
    } catch (const CLI::OptionNotFound&) {
      break;
    }
    const std::string expected = expectation(*v);
    if (expected.empty()) continue;
    const CLI::Validator original = *v;
    v->operation([original, expected](std::string& input) {
      std::string value = input;
      if (original(value).empty()) return std::string();
      return "expected " + expected + ", got " + input;
    });
  }
}

inline void tidy(CLI::App& app) {
  for (CLI::Option* opt : app.get_options()) tidy_option(opt);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) tidy(*sub);
}

// A flag given a value (`--check=2`): CLI11 would say "check was given a disallowed flag override";
// named with the option and the word given instead. Only `--flag=true` is accepted as a flag.
inline std::optional<std::string> flag_given_value(CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--") break;
    const auto eq = a.find('=');
    if (a.rfind("--", 0) != 0 || eq == std::string::npos || a.substr(eq + 1) == "true") continue;
    const std::string name = a.substr(0, eq);
    std::vector<CLI::App*> apps{&app};
    for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) apps.push_back(sub);
    for (CLI::App* s : apps)
      for (const CLI::Option* opt : s->get_options())
        if (opt->get_expected_max() == 0 && opt->check_lname(name.substr(2)))
          return "(command line): " + name + ": a flag takes no value, got '" + a + "'";
  }
  return std::nullopt;
}

// CLI11 reports an unknown first word only as "A subcommand is required": name it and the choices.
inline std::optional<std::string> unknown_subcommand(CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return std::nullopt;
  std::string names;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    if (sub->get_name() == argv[1]) return std::nullopt;
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  return "(command line): unknown subcommand '" + std::string(argv[1]) + "': expected one of " + names;
}

namespace detail {
// A word CLI11 reads as a value, not as an option: "-", a number ("-0.5", "-1e3").
inline bool is_value_word(const std::string& a) {
  if (a.size() < 2 || a[0] != '-') return true;
  char* end = nullptr;
  std::strtod(a.c_str(), &end);
  return end != nullptr && *end == '\0';
}

inline const CLI::Option* find_option(const CLI::App& app, const std::string& word) {
  for (const CLI::Option* opt : app.get_options()) {
    if (word.rfind("--", 0) == 0) {
      if (opt->check_lname(word.substr(2))) return opt;
    } else if (opt->check_sname(word.substr(1, 1))) {
      return opt;
    }
  }
  return nullptr;
}
}  // namespace detail

// A word that starts like an option but names none of the current (sub)command's options.
// Walks the words as CLI11 does: an option that takes values skips them (a value may be a negative
// number or, for a single-valued option, any word); a bare word that names a subcommand enters it.
inline std::optional<std::string> unknown_option(CLI::App& app, int argc, char** argv) {
  CLI::App* current = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--") break;
    if (detail::is_value_word(a)) {
      for (CLI::App* sub : current->get_subcommands([](CLI::App*) { return true; }))
        if (sub->check_name(a)) {
          current = sub;
          break;
        }
      continue;
    }
    const std::string word = a.substr(0, a.find('='));
    const CLI::Option* opt = detail::find_option(*current, word);
    if (opt == nullptr && current != &app) opt = detail::find_option(app, word);  // options of the root
    const bool short_cluster = word.rfind("--", 0) != 0 && word.size() > 2;
    if (opt == nullptr)  // `---json` included: no option's long name starts with '-'
      return "(command line): unknown option '" + word + "'" +
             (current == &app ? std::string() : " for '" + current->get_name() + "'") +
             ": see --help for the options";
    if (opt->get_expected_max() == 0 || a.find('=') != std::string::npos || short_cluster) continue;
    if (opt->get_expected_max() == 1) {
      ++i;  // its value, whatever it looks like
      continue;
    }
    while (i + 1 < argc && detail::is_value_word(argv[i + 1])) ++i;
  }
  return std::nullopt;
}

}  // namespace hhc::cli_rules
