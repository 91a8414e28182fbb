// Bounded input files: a regular file of at most `limit` bytes, read with every call checked. Devices,
// FIFOs, sockets and folders are refused without blocking (opened O_NONBLOCK, then fstat), and a file
// longer than the limit is refused after reading at most limit + 1 bytes (an endless source cannot
// exhaust memory). Header-only so that the runtime library can use it without a link dependency.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>
#include <string>

namespace hhc::io {

// The case-file and JSON-input size limit (docs/cases.md): 1 MiB, about 100 times the largest case.
constexpr std::size_t kInputLimitBytes = std::size_t{1} << 20;

// Reads `path` into *content; on failure returns what was expected instead (for an InputError's
// "expected ..."), with the system's reason.
inline std::optional<std::string> read_regular_file(const std::string& path, std::size_t limit, std::string* content) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return std::string("a readable file (") + std::strerror(errno) + ")";
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    return std::string("a readable file (") + std::strerror(e) + ")";
  }
  const char* kind = S_ISDIR(st.st_mode)    ? "a folder"
                     : S_ISFIFO(st.st_mode) ? "a FIFO"
                     : S_ISCHR(st.st_mode)  ? "a character device"
                     : S_ISBLK(st.st_mode)  ? "a block device"
                     : S_ISSOCK(st.st_mode) ? "a socket"
                                            : nullptr;
  if (kind != nullptr || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return std::string("a regular file, not ") + (kind ? kind : "a special file");
  }
  const std::string too_big = "a file of at most " + std::to_string(limit) + " bytes";
  if (static_cast<unsigned long long>(st.st_size) > limit) {
    ::close(fd);
    return too_big + " (it has " + std::to_string(static_cast<long long>(st.st_size)) + ")";
  }
  std::string s;
  char buf[65536];
  for (;;) {
    const ssize_t r = ::read(fd, buf, sizeof buf);
    if (r < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      return std::string("a readable file (read error: ") + std::strerror(e) + ")";
    }
    if (r == 0) break;
    s.append(buf, static_cast<std::size_t>(r));
    if (s.size() > limit) {
      ::close(fd);
      return too_big + " (it grew while being read)";
    }
  }
  ::close(fd);
  *content = std::move(s);
  return std::nullopt;
}

}  // namespace hhc::io
