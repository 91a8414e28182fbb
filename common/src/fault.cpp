#include "hhc_common/fault.hpp"

#include <signal.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <string>

namespace hhc::fault {

namespace {

struct Spec {
  bool active = false;
  long write_n = 0;         // write:N
  std::string point;        // signal:POINT[:N]
  long point_n = 1;
};

const Spec& spec() {
  static const Spec s = [] {
    Spec r;
    const char* v = std::getenv("HHC_TEST_FAULT");
    if (v == nullptr || *v == '\0') return r;
    const std::string t = v;
    if (t.rfind("write:", 0) == 0) {
      r.write_n = std::strtol(t.c_str() + 6, nullptr, 10);
      r.active = r.write_n > 0;
    } else if (t.rfind("signal:", 0) == 0) {
      std::string rest = t.substr(7);
      const auto colon = rest.find(':');
      if (colon != std::string::npos) {
        r.point_n = std::strtol(rest.c_str() + colon + 1, nullptr, 10);
        rest = rest.substr(0, colon);
      }
      r.point = rest;
      r.active = !r.point.empty() && r.point_n > 0;
    }
    return r;
  }();
  return s;
}

}  // namespace

bool fail_this_write() {
  const Spec& s = spec();
  if (!s.active || s.write_n <= 0) return false;
  static std::atomic<long> count{0};  // checked writes may come from several threads
  return ++count == s.write_n;
}

void point(const char* name) {
  const Spec& s = spec();
  if (!s.active || s.point.empty() || s.point != name) return;
  static std::mutex m;  // points may be reached from several threads (hhcsim run --jobs)
  static std::map<std::string, long> visits;
  long n = 0;
  {
    const std::lock_guard<std::mutex> lock(m);
    n = ++visits[name];
  }
  if (n == s.point_n) ::raise(SIGTERM);
}

const char* argument(const char* kind) {
  const char* v = std::getenv("HHC_TEST_FAULT");
  const std::size_t n = std::strlen(kind);
  if (v == nullptr || std::strncmp(v, kind, n) != 0 || v[n] != ':') return "";
  return v + n + 1;
}

}  // namespace hhc::fault
