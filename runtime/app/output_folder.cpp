#include "output_folder.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "hhc/case.hpp"
#include "hhc/cli.hpp"
#include "hhc_common/io.hpp"
#include "hhc_common/read.hpp"

namespace hhc::cli {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {
constexpr const char* kManifest = "manifest.json";
}

OutputFolder::OutputFolder(std::string dir, std::string tool, std::string option)
    : dir_(std::move(dir)), tool_(std::move(tool)) {
  std::error_code ec;
  const fs::path d(dir_);
  if (!fs::exists(d, ec)) {
    fs::create_directories(d, ec);
    if (ec) throw InputError(dir_, option, "a folder that can be created (" + hhc::io::describe(dir_, ec.value()) + ")");
  }
  if (!fs::is_directory(d, ec)) throw InputError(dir_, option, "a folder (it exists and is not one)");
  // What a previous run of this tool wrote, if it did.
  std::set<std::string> previous;
  bool ours = false;
  std::string text;
  if (fs::exists(d / kManifest, ec) && !hhc::io::read_regular_file((d / kManifest).string(), hhc::io::kInputLimitBytes, &text)) {
    const json m = json::parse(text, nullptr, false);
    if (m.is_object() && m.value("tool", "") == tool_ && m.contains("files") && m["files"].is_array()) {
      ours = true;
      for (const auto& f : m["files"])
        if (f.is_string()) previous.insert(f.get<std::string>());
    }
  }
  std::vector<fs::path> remove;
  for (const auto& e : fs::directory_iterator(d, ec)) {
    const std::string name = e.path().filename().string();
    const bool listed = ours && (name == kManifest || previous.count(name));
    const bool temporary = hhc::io::is_temporary_name(name);  // left by a killed run
    if ((listed || (ours && temporary)) && e.is_regular_file(ec)) {
      remove.push_back(e.path());
      continue;
    }
    throw InputError(dir_, option,
                     ours ? "a folder holding only what a previous `" + tool_ + "` wrote (manifest.json), but it also holds '" +
                                name + "'"
                          : "a new or empty folder, or one a previous `" + tool_ + "` wrote (it has no manifest.json of `" +
                                tool_ + "` and holds '" + name + "')");
  }
  if (ec) throw InputError(dir_, option, "a readable folder (" + hhc::io::describe(dir_, ec.value()) + ")");
  // Replace the previous results completely: the manifest last, so an interruption here is repeatable.
  for (const auto& p : remove)
    if (p.filename() != kManifest) fs::remove(p, ec);
  write_manifest(false);
}

std::string OutputFolder::file(const std::string& name) {
  record({name});
  return (fs::path(dir_) / name).string();
}

void OutputFolder::record(const std::vector<std::string>& names) {
  bool added = false;
  for (const auto& n : names) added = files_.insert(n).second || added;
  if (added) write_manifest(false);
}

void OutputFolder::finish() {
  std::set<std::string> existing;
  std::error_code ec;
  for (const auto& n : files_)
    if (fs::exists(fs::path(dir_) / n, ec)) existing.insert(n);
  files_ = existing;
  write_manifest(true);
}

void OutputFolder::write_manifest(bool complete) {
  json m;
  m["tool"] = tool_;
  m["complete"] = complete;
  m["note"] = complete ? "every file this run wrote" : "the run is in progress or was interrupted: files it may have written";
  m["files"] = std::vector<std::string>(files_.begin(), files_.end());
  write_file_atomically((fs::path(dir_) / kManifest).string(), m.dump(2) + "\n");
}

}  // namespace hhc::cli
