// hhc-derive: derive every kernel and write generated/ (docs/contracts.md).
//
//   hhc-derive [--out DIR] [--templates DIR] [--check] [--ordering-log]
//
// All files are rendered in memory first; only then are they written (each to a temporary name,
// renamed when complete), so a failed derivation or a bad argument leaves the output untouched.
// Exit codes: 0 success (or generated/ up to date with --check); 1 generated/ is stale (--check)
// or an internal error; 2 bad input (unwritable output directory, missing templates).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <unistd.h>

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

// Write all files into dir atomically per file; returns an error message or "".
std::string write_all(const fs::path& dir, const std::map<std::string, std::string>& files) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) return "cannot create output directory " + dir.string();
  if (access(dir.c_str(), W_OK) != 0) return "output directory " + dir.string() + " is not writable";
  const std::string suffix = ".tmp." + std::to_string(getpid());
  std::vector<fs::path> written;
  for (const auto& [name, bytes] : files) {
    const fs::path tmp = dir / (name + suffix);
    std::ofstream f(tmp, std::ios::binary);
    f << bytes;
    f.close();
    if (!f) {
      for (const auto& w : written) fs::remove(w, ec);
      fs::remove(tmp, ec);
      return "cannot write " + tmp.string();
    }
    written.push_back(tmp);
  }
  for (const auto& [name, bytes] : files) fs::rename(dir / (name + suffix), dir / name);
  // Remove generator-owned files that the model no longer produces.
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && generator_owned(e.path()) && !files.count(e.path().filename().string()))
      fs::remove(e.path(), ec);
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hhc-derive: derive the blade kinematics and loads and emit C++ kernels with analytic Jacobians"};
  std::string out = std::string(HHC_SOURCE_DIR) + "/generated";
  std::string templates = std::string(HHC_SOURCE_DIR) + "/templates";
  bool check = false, ordering_log = false;
  app.add_option("--out", out, "output directory (default: the source tree's generated/)");
  app.add_option("--templates", templates, "template directory (default: the source tree's templates/)");
  app.add_flag("--check", check, "regenerate in memory and fail with a diff if the output directory is stale");
  app.add_flag("--ordering-log", ordering_log,
               "also print, for every ordered kernel output, its leading order and the number of terms "
               "kept and dropped by the ordering scheme (docs/ordering.md), to stderr");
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
      for (const auto& e : fs::directory_iterator(out))
        if (e.is_regular_file() && generator_owned(e.path()) && !files.count(e.path().filename().string()))
          stale.insert(e.path().filename().string() + " (no longer generated)");
    if (stale.empty()) {
      std::cerr << "hhc-derive --check: " << out << " is up to date (" << files.size() << " files)\n";
      return 0;
    }
    char tmpl[] = "/tmp/hhc-derive-check-XXXXXX";
    const char* tmp = mkdtemp(tmpl);
    if (tmp && write_all(tmp, files).empty()) {
      const std::string cmd = "diff -ru '" + out + "' '" + std::string(tmp) + "' 1>&2";
      [[maybe_unused]] int rc = std::system(cmd.c_str());
      fs::remove_all(tmp);
    }
    std::cerr << "hhc-derive --check: generated/ is STALE (" << stale.size() << " files differ:";
    for (const auto& s : stale) std::cerr << " " << s;
    std::cerr << ").\nUpdate it with: cmake --build build --target regenerate   (or build/bin/hhc-derive)\n";
    return 1;
  }

  const std::string err = write_all(out, files);
  if (!err.empty()) return bad_input(err);
  std::cerr << "hhc-derive: wrote " << files.size() << " files to " << out << "\n";
  return 0;
}
