// An output folder that cannot mix two runs (docs/robustness.md, "Output folders"). A command that
// writes a folder (hhcsim run) takes it through this class:
//   - a folder that does not exist is created; an empty folder is used;
//   - a folder whose manifest.json says this tool wrote it has every file that manifest lists
//     removed first, so nothing of the previous run (complete or interrupted) stays beside the new one;
//   - anything else (a file the manifest does not list, a subfolder, a folder another program
//     wrote) is refused before anything is written: InputError (exit 2) naming the first such entry.
// manifest.json is rewritten (atomically) before each file is written, so at any moment, even after
// a kill -9, it lists everything this run may have written; finish() marks it complete.
#pragma once

#include <set>
#include <string>
#include <vector>

namespace hhc::cli {

class OutputFolder {
 public:
  // `tool`: "hhcsim run"; `option`: the option that named the folder ("--out"), for messages;
  // `also`: files written by a child process (figures), recorded before it runs.
  OutputFolder(std::string dir, std::string tool, std::string option);
  // The path of `name` in the folder; records it in the manifest first.
  std::string file(const std::string& name);
  void record(const std::vector<std::string>& names);
  // Marks the manifest complete, listing the recorded files that exist.
  void finish();

 private:
  void write_manifest(bool complete);
  std::string dir_, tool_;
  std::set<std::string> files_;
};

}  // namespace hhc::cli
