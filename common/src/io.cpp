#include "hhc_common/io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>

#include "hhc_common/cleanup.hpp"
#include "hhc_common/fault.hpp"

namespace hhc::io {

bool is_path_error(int err) {
  switch (err) {
    case EACCES:
    case EPERM:
    case ENOENT:
    case ENOTDIR:
    case EISDIR:
    case ENAMETOOLONG:
    case EROFS:
    case ELOOP:
    case EEXIST:
    case ETXTBSY:
    case EXDEV:
      return true;
    default:
      return false;  // ENOSPC, EIO, EFBIG, EDQUOT, EPIPE, ...
  }
}

std::string describe(const std::string& path, int err) { return path + ": " + std::strerror(err); }

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& doing, int err) {
  throw WriteError("cannot " + doing + " " + describe(path, err), err, is_path_error(err));
}

// write(2) until everything is written; returns 0 or the errno of the failing call.
int write_all(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    if (fault::fail_this_write()) return ENOSPC;
    const std::size_t chunk = n > (1u << 20) ? (1u << 20) : n;  // several calls for large files
    const ssize_t w = ::write(fd, p, chunk);
    if (w < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (w == 0) return EIO;
    p += w;
    n -= static_cast<std::size_t>(w);
    if (n > 0) fault::point("write");
  }
  return 0;
}

}  // namespace

bool is_temporary_name(const std::string& name, long* pid) {
  const auto at = name.rfind(".tmp.");
  if (at == std::string::npos || at == 0) return false;
  const std::string digits = name.substr(at + 5);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) return false;
  if (pid) *pid = std::stol(digits);
  return true;
}

int write_new_file(const std::string& path, const std::string& content) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) fail(path, "write", errno);
  const int slot = cleanup::add_file(path);
  int err = write_all(fd, content.data(), content.size());
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(path.c_str());
    cleanup::release(slot);
    fail(path, "write", err);
  }
  return slot;
}

void write_file_atomically(const std::string& path, const std::string& content) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) fail(path, "write", EISDIR);
  const std::string tmp = path + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0 && errno == EEXIST) {  // our own leftover (same pid): replace it
    ::unlink(tmp.c_str());
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  }
  if (fd < 0) fail(path, "write", errno);  // the user's path in the message, not the temporary name
  cleanup::Guard guard(cleanup::add_file(tmp));
  int err = write_all(fd, content.data(), content.size());
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err == 0 && ::rename(tmp.c_str(), path.c_str()) != 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    fail(path, "write", err);
  }
}

namespace {
// When stdout is not a terminal, std::cout writes into this buffer and finish_stdout() writes it to
// descriptor 1 with every write(2) checked: the errno of a failure is the one reported.
std::stringbuf g_stdout_buffer;
std::streambuf* g_stdout_original = nullptr;
}  // namespace

void start() {
  cleanup::install();
  if (!::isatty(STDOUT_FILENO) && g_stdout_original == nullptr) g_stdout_original = std::cout.rdbuf(&g_stdout_buffer);
}

int finish_stdout(const char* tool) {
  int err = 0;
  bool bad = false;
  if (g_stdout_original != nullptr) {
    std::cout.rdbuf(g_stdout_original);
    g_stdout_original = nullptr;
    const std::string out = g_stdout_buffer.str();
    err = write_all(STDOUT_FILENO, out.data(), out.size());
    bad = err != 0;
  }
  errno = 0;
  std::cout.flush();
  if (!std::cout.good()) {
    bad = true;
    if (err == 0) err = errno;
  }
  errno = 0;
  if (std::fflush(stdout) != 0 && err == 0) err = errno;
  if (std::ferror(stdout)) bad = true;
  if (err != 0) bad = true;
  // Close descriptor 1 so that a delayed error (NFS, quota) is seen too; stdio's own exit-time flush
  // then has nothing left to do.
  if (::close(STDOUT_FILENO) != 0 && errno != EBADF) {
    if (err == 0) err = errno;
    bad = true;
  }
  if (!bad) return 0;
  std::cerr << tool << ": error: cannot write standard output: "
            << (err != 0 ? std::strerror(err) : "the stream reported an error") << "\n";
  return 1;
}

int exit_with(int rc, const char* tool) {
  const int out = finish_stdout(tool);
  if (out != 0 && rc != 2) return 1;  // bad input (2) stays bad input; anything else cut short is 1
  return rc;
}

}  // namespace hhc::io
