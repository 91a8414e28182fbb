// hhc-derive: derive every kernel and write generated/ (docs/contracts.md).
//
//   hhc-derive [--out DIR] [--templates DIR] [--check] [--ordering-log]
//
// All files are rendered in memory first; only then are they written (each to a temporary name,
// renamed when complete), so a failed derivation or a bad argument leaves the output untouched.
// Exit codes: 0 success (or generated/ up to date with --check); 1 generated/ is stale (--check)
// or an internal error; 2 bad input (unwritable output directory, missing templates).
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <iostream>
#include <set>
#include <sstream>
#include <optional>
#include <signal.h>
#include <unistd.h>

#include "hhc_common/cleanup.hpp"
#include "hhc_common/cli.hpp"
#include "hhc_common/fault.hpp"
#include "hhc_common/io.hpp"
#include "hhc_derive/emit.hpp"
#include "hhc_derive/model.hpp"
#include "hhc_derive/ordering.hpp"

namespace fs = std::filesystem;

namespace {

bool generator_owned(const fs::path& p) {
  const std::string ext = p.extension().string();
  return ext == ".hpp" || ext == ".cpp" || p.filename() == "manifest.json";
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

int bad_input(const std::string& msg) {
  std::cerr << "hhc-derive: error: " << msg << "\n";
  return 2;
}

// Lines of a text (the last one without its newline, if any).
std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> v;
  std::size_t a = 0;
  while (a < s.size()) {
    const std::size_t b = s.find('\n', a);
    v.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return v;
}

// The difference of one stale file, done in-process (no `diff` child, no shell): the lines between
// the common first and last lines, as one unified hunk, at most `limit` lines of each side.
void print_difference(const std::string& name, const std::string& old_text, const std::string& new_text,
                      std::ostream& os, std::size_t limit = 40) {
  const auto a = lines_of(old_text), b = lines_of(new_text);
  std::size_t p = 0;
  while (p < a.size() && p < b.size() && a[p] == b[p]) ++p;
  std::size_t s = 0;
  while (s < a.size() - p && s < b.size() - p && a[a.size() - 1 - s] == b[b.size() - 1 - s]) ++s;
  const std::size_t na = a.size() - p - s, nb = b.size() - p - s;
  os << "--- " << name << " (committed)\n+++ " << name << " (regenerated)\n";
  os << "@@ -" << p + 1 << "," << na << " +" << p + 1 << "," << nb << " @@\n";
  for (std::size_t i = 0; i < na && i < limit; ++i) os << "-" << a[p + i] << "\n";
  if (na > limit) os << "  ... " << na - limit << " more removed lines\n";
  for (std::size_t i = 0; i < nb && i < limit; ++i) os << "+" << b[p + i] << "\n";
  if (nb > limit) os << "  ... " << nb - limit << " more added lines\n";
}

// A temporary file of an hhc-derive (or hhcsim) that is no longer running: left by a crash or kill -9.
bool orphan_temporary(const std::string& name) {
  long pid = 0;
  if (!hhc::io::is_temporary_name(name, &pid)) return false;
  return pid <= 0 || (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH);
}

// Write all files into dir: every file to a temporary name first (each write checked), then all
// renamed; a failure or a signal before the renames removes the temporary files and leaves dir as it
// was. Returns an error (with the system's reason and whether it is the user's path) or nullopt.
std::optional<hhc::io::WriteError> write_all(const fs::path& dir, const std::map<std::string, std::string>& files) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return hhc::io::WriteError("cannot create output directory " + hhc::io::describe(dir.string(), ec.value()),
                                     ec.value(), true);
  if (!fs::is_directory(dir)) return hhc::io::WriteError("output directory " + dir.string() + " is not a directory",
                                                         ENOTDIR, true);
  if (access(dir.c_str(), W_OK) != 0)
    return hhc::io::WriteError("output directory " + hhc::io::describe(dir.string(), errno) + " (not writable)",
                               errno, true);
  const std::string suffix = ".tmp." + std::to_string(getpid());
  std::vector<hhc::cleanup::Guard> guards;
  std::vector<fs::path> written;
  for (const auto& [name, bytes] : files) {
    const fs::path tmp = dir / (name + suffix);
    try {
      guards.emplace_back(hhc::io::write_new_file(tmp.string(), bytes));
    } catch (const hhc::io::WriteError& e) {
      for (const auto& w : written) fs::remove(w, ec);
      return hhc::io::WriteError(std::string(e.what()) + " (output directory left unchanged)", e.error_number(),
                                 e.user_path());
    }
    written.push_back(tmp);
    hhc::fault::point("regenerate");
  }
  for (const auto& [name, bytes] : files) {
    fs::rename(dir / (name + suffix), dir / name, ec);
    if (ec) {
      for (const auto& w : written) fs::remove(w, ec);
      return hhc::io::WriteError("cannot rename into " + hhc::io::describe((dir / name).string(), ec.value()),
                                 ec.value(), hhc::io::is_path_error(ec.value()));
    }
  }
  // Remove generator-owned files that the model no longer produces, and orphan temporary files.
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string fname = e.path().filename().string();
    if (e.is_regular_file() && ((generator_owned(e.path()) && !files.count(fname)) || orphan_temporary(fname)))
      fs::remove(e.path(), ec);
  }
  return std::nullopt;
}

int run(int argc, char** argv);

}  // namespace

// Every exit path flushes and checks standard output (--help goes there).
int main(int argc, char** argv) {
  hhc::io::start();
  return hhc::io::exit_with(run(argc, argv), "hhc-derive");
}

namespace {

int run(int argc, char** argv) {
  CLI::App app{"hhc-derive: derive the blade kinematics and loads and emit C++ kernels with analytic Jacobians"};
  std::string out = std::string(HHC_SOURCE_DIR) + "/generated";
  std::string templates = std::string(HHC_SOURCE_DIR) + "/templates";
  bool check = false, ordering_log = false;
  app.add_option("--out", out, "output directory (default: the source tree's generated/)");
  app.add_option("--templates", templates, "template directory (default: the source tree's templates/)");
  app.add_flag("--check", check, "regenerate in memory and fail with a diff if the output directory is stale");
  app.add_flag("--ordering-log", ordering_log,
               "also print, for every ordered kernel output, its leading order and the number of terms "
               "kept and dropped by the ordering scheme (docs/ordering.md), and for every restore kernel its "
               "group (docs/ordering.md 6.5), to stderr");
  hhc::cli_rules::tidy(app);  // flags take no value: --check=2 is refused (hhc_common/cli.hpp)
  if (const auto flag = hhc::cli_rules::flag_given_value(app, argc, argv)) return bad_input(*flag);
  if (const auto word = hhc::cli_rules::unknown_option(app, argc, argv)) return bad_input(*word);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (!fs::is_directory(templates)) return bad_input("template directory " + templates + " does not exist");

  std::map<std::string, std::string> files;
  try {
    files = hhc::derive::generate_all(templates);
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (what.rfind("template", 0) == 0) return bad_input(what);
    std::cerr << "hhc-derive: derivation failed: " << what << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "hhc-derive: derivation failed: " << e.what() << "\n";
    return 1;
  }

  if (ordering_log) {
    std::vector<std::string> log;
    for (const auto& p : hhc::derive::all_programs()) {
      if (p.name != "aero_unsteady" && p.name != "aero_quasisteady" && p.name != "aero_typical_section" &&
          p.name != "inertia")
        continue;
      hhc::derive::consistent_ordered_program(p, &log);
      hhc::derive::report_ordered_program(p, &log);
      hhc::derive::restored_ordered_programs(p, &log);  // the restore kernels (docs/ordering.md 6.5)
    }
    for (const auto& l : log) std::cerr << "ordering: " << l << "\n";
  }

  if (check) {
    std::set<std::string> stale;
    for (const auto& [name, bytes] : files) {
      const fs::path p = fs::path(out) / name;
      if (!fs::exists(p) || read_file(p) != bytes) stale.insert(name);
    }
    if (fs::is_directory(out))
      for (const auto& e : fs::directory_iterator(out)) {
        const std::string fname = e.path().filename().string();
        if (!e.is_regular_file()) continue;
        if (hhc::io::is_temporary_name(fname))
          stale.insert(fname + " (temporary file left by an interrupted run)");
        else if (generator_owned(e.path()) && !files.count(fname))
          stale.insert(fname + " (no longer generated)");
      }
    if (stale.empty()) {
      std::cerr << "hhc-derive --check: " << out << " is up to date (" << files.size() << " files)\n";
      return 0;
    }
    for (const auto& [name, bytes] : files) {
      const fs::path p = fs::path(out) / name;
      if (!fs::exists(p))
        std::cerr << "only in the regenerated output: " << name << "\n";
      else if (stale.count(name))
        print_difference((fs::path(out) / name).string(), read_file(p), bytes, std::cerr);
    }
    std::cerr << "hhc-derive --check: generated/ is STALE (" << stale.size() << " files differ:";
    for (const auto& s : stale) std::cerr << " " << s;
    std::cerr << ").\nUpdate it with: cmake --build build --target regenerate   (or build/bin/hhc-derive)\n";
    return 1;
  }

  if (const auto err = write_all(out, files)) {
    std::cerr << "hhc-derive: error: " << err->what() << "\n";
    return err->exit_code();
  }
  std::cerr << "hhc-derive: wrote " << files.size() << " files to " << out << "\n";
  return 0;
}

}  // namespace
