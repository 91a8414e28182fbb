#include "hhc_common/cleanup.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <climits>
#include <cstring>

namespace hhc::cleanup {

namespace {

enum Kind : int { kFree = 0, kFile = 1, kFolder = 2, kGroup = 3 };

constexpr int kSlots = 128;
struct Slot {
  volatile sig_atomic_t kind = kFree;  // written last on add, first on release
  pid_t pgid = 0;
  char path[PATH_MAX] = {};
};
Slot g_slots[kSlots];
std::atomic<bool> g_installed{false};

void on_signal(int sig) {
  for (auto& s : g_slots)
    if (s.kind == kGroup && s.pgid > 0) ::kill(-s.pgid, SIGTERM);
  for (auto& s : g_slots)
    if (s.kind == kFile) ::unlink(s.path);
  for (auto& s : g_slots)
    if (s.kind == kFolder) ::rmdir(s.path);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

int add(Kind kind, const std::string& path, pid_t pgid) {
  if (path.size() >= PATH_MAX) return -1;
  // Slots are claimed by the main thread only (the tools are single-threaded where they write).
  for (int i = 0; i < kSlots; ++i) {
    Slot& s = g_slots[i];
    if (s.kind != kFree) continue;
    std::memcpy(s.path, path.c_str(), path.size() + 1);
    s.pgid = pgid;
    std::atomic_signal_fence(std::memory_order_seq_cst);
    s.kind = kind;
    return i;
  }
  return -1;
}

}  // namespace

void install() {
  if (g_installed.exchange(true)) return;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  sigaddset(&sa.sa_mask, SIGHUP);
  sa.sa_flags = 0;
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    ::sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // e.g. started with nohup: keep ignoring
    ::sigaction(sig, &sa, nullptr);
  }
}

int add_file(const std::string& path) { return add(kFile, path, 0); }
int add_folder(const std::string& path) { return add(kFolder, path, 0); }
int add_process_group(pid_t pgid) { return add(kGroup, "", pgid); }

void release(int slot) {
  if (slot < 0 || slot >= kSlots) return;
  g_slots[slot].kind = kFree;
  std::atomic_signal_fence(std::memory_order_seq_cst);
}

}  // namespace hhc::cleanup
