// Checked output for the three tools (hhcsim, hhc-derive, hhc-verify): every write is checked, a
// failed or short write is an error carrying the system's reason (strerror), files are written
// through a temporary name that is removed on failure and on SIGINT/SIGTERM/SIGHUP (cleanup.hpp),
// and standard output is flushed and checked before the exit code is returned (docs/robustness.md).
#pragma once

#include <stdexcept>
#include <string>

namespace hhc::io {

// A write that failed. user_path: the path the user named cannot be used (EACCES, ENOENT, ENOTDIR,
// EISDIR, ENAMETOOLONG, EROFS, ELOOP, EEXIST...): bad input, exit 2. Otherwise the device failed
// (ENOSPC, EIO, EFBIG, EDQUOT, EPIPE): exit 1.
class WriteError : public std::runtime_error {
 public:
  WriteError(const std::string& what, int err, bool user_path)
      : std::runtime_error(what), err_(err), user_path_(user_path) {}
  int error_number() const { return err_; }
  bool user_path() const { return user_path_; }
  int exit_code() const { return user_path_ ? 2 : 1; }

 private:
  int err_;
  bool user_path_;
};

// Whether errno value `err` means the path cannot be used (exit 2) rather than a failing device.
bool is_path_error(int err);

// "PATH: REASON" for errno `err` (strerror).
std::string describe(const std::string& path, int err);

// Write `content` to `path` through `path.tmp.PID` in the same folder (created exclusively, every
// write(2) checked, closed and checked, renamed onto `path`). On any failure the temporary file is
// removed and WriteError is thrown; `path` is then either its previous content or absent, never
// half-written. The temporary file is registered for removal on SIGINT/SIGTERM/SIGHUP while it exists.
void write_file_atomically(const std::string& path, const std::string& content);

// Write `content` to the new file `path` (created exclusively; every write checked). On failure the
// file is removed and WriteError is thrown. On success the file stays registered for removal on a
// signal until the returned guard is destroyed (for writers that rename several files at the end).
// Returns the cleanup slot (cleanup::Guard(slot) releases it).
int write_new_file(const std::string& path, const std::string& content);

// Call first in main(): installs the signal cleanup (cleanup.hpp) and, when stdout is not a terminal,
// gives it a 1 MiB buffer, so that results up to that size reach the file in one write at the end
// (the error, if any, is then seen with its errno by finish_stdout).
void start();

// Flush std::cout and stdout and check them (and close descriptor 1): returns 0, or prints
// "TOOL: error: cannot write standard output: REASON" to stderr and returns 1. Call it once, last.
int finish_stdout(const char* tool);

// main()'s exit code after the action returned `rc`: a failed standard output turns 0 (or 3) into 1.
int exit_with(int rc, const char* tool);

// The temporary names write_file_atomically uses: NAME.tmp.PID. True if `name` is one of them,
// with *pid set to the writer's process id.
bool is_temporary_name(const std::string& name, long* pid = nullptr);

}  // namespace hhc::io
