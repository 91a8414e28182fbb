// What to undo when the process is interrupted (SIGINT, SIGTERM, SIGHUP): temporary files to remove,
// empty folders to remove, child process groups to terminate. The handler only calls async-signal-
// safe functions (unlink, rmdir, kill), then restores the default action and re-raises the signal, so
// the exit status still says which signal ended the process.
#pragma once

#include <sys/types.h>

#include <string>

namespace hhc::cleanup {

// Install the handler (idempotent). Every tool calls it at the start of main().
void install();

// Register a path to unlink on a signal; returns a slot id (or -1 if the registry is full: the
// path is then not protected, which the caller may ignore). release() forgets the slot.
int add_file(const std::string& path);
// A folder removed with rmdir (only if empty) on a signal, after the files.
int add_folder(const std::string& path);
// A child process group terminated (SIGTERM to -pgid) on a signal.
int add_process_group(pid_t pgid);
void release(int slot);

// RAII: a registered path or group for the lifetime of the guard.
class Guard {
 public:
  Guard() = default;
  explicit Guard(int slot) : slot_(slot) {}
  Guard(const Guard&) = delete;
  Guard& operator=(const Guard&) = delete;
  Guard(Guard&& o) noexcept : slot_(o.slot_) { o.slot_ = -1; }
  ~Guard() { release(slot_); }

 private:
  int slot_ = -1;
};

}  // namespace hhc::cleanup
