// hhcsim subcommands. Each subcommand lives in its own runtime/app/<name>.cpp and registers
// itself on the CLI11 app through one function declared here; main() (runtime/app/hhcsim.cpp)
// calls each register function and runs the selected action. An action returns the exit code:
// 0 success, 2 bad input (hhc::InputError), 3 not converged, 1 anything else (docs/contracts.md).
#pragma once

#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace hhc::cli {

using Action = std::function<int()>;

// `hhcsim modes CASE [--json] [--csv FILE] [--elements N] [--collective-deg DEG]`
void register_modes(CLI::App& app, Action& action);

// `hhcsim hover CASE ...` and `hhcsim response CASE --mu M ...` (runtime/app/response.cpp)
void register_response(CLI::App& app, Action& action);

// `hhcsim hhc CASE --mu M --controller ...` and `hhcsim hhc-open CASE --mu M --study ...` (runtime/app/hhc.cpp)
void register_hhc(CLI::App& app, Action& action);

// `hhcsim run CASE --out DIR [--quick]`: the report's studies of one rotor (runtime/app/run.cpp)
void register_run(CLI::App& app, Action& action);

// Write `content` to `path` through a temporary name in the same folder, renamed when complete.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace hhc::cli
