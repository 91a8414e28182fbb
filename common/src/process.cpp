#include "hhc_common/process.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "hhc_common/cleanup.hpp"
#include "hhc_common/fault.hpp"

namespace hhc::process {

int run(const std::vector<std::string>& argv, const Options& options, std::string* error) {
  if (argv.empty() || argv[0].empty() || argv[0][0] != '/') {
    if (error) *error = "not an absolute program path";
    return -1;
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  // Block the cleanup signals around fork so the group is registered before a handler can run.
  sigset_t block, old;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  sigaddset(&block, SIGHUP);
  ::sigprocmask(SIG_BLOCK, &block, &old);
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::sigprocmask(SIG_SETMASK, &old, nullptr);
    if (error) *error = std::strerror(e);
    return -1;
  }
  if (pid == 0) {
    ::setpgid(0, 0);                       // own process group: a terminal's ^C goes to us, we pass it on
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);    // terminated if the parent dies, whatever the cause
    if (::getppid() != parent) ::_exit(127);  // the parent died before prctl took effect
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::signal(sig, SIG_DFL);
    ::sigprocmask(SIG_SETMASK, &old, nullptr);
    if (options.stdout_to_stderr) ::dup2(STDERR_FILENO, STDOUT_FILENO);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also from the parent: no race with the child's own call
  cleanup::Guard guard(cleanup::add_process_group(pid));
  ::sigprocmask(SIG_SETMASK, &old, nullptr);
  if (options.fault_point) fault::point(options.fault_point);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno == EINTR) continue;
    if (error) *error = std::strerror(errno);
    return -1;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

}  // namespace hhc::process
