// Child processes without a shell: fork + execv with an argument vector. The child runs in its own
// process group and receives SIGTERM when its parent dies (PR_SET_PDEATHSIG), and the group is
// registered with the signal cleanup (cleanup.hpp), so an interrupted tool leaves no child running.
#pragma once

#include <string>
#include <vector>

namespace hhc::process {

struct Options {
  bool stdout_to_stderr = false;  // the child's stdout goes to our stderr (stdout is for results)
  const char* fault_point = nullptr;  // fault::point(name) is visited while the child runs (tests)
};

// Run argv[0] (an absolute path) with argv; wait for it. Returns its exit status (0-255), 128 + the
// signal number if it was killed, or -1 if it could not be started (errno-described in *error).
int run(const std::vector<std::string>& argv, const Options& options = {}, std::string* error = nullptr);

}  // namespace hhc::process
