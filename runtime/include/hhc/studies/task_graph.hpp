// A small pool for the independent studies of `hhcsim run --jobs N` (docs/cli.md, "hhcsim run"):
// tasks with dependencies, run on N threads (std::thread) or, with N = 1, one after the other in
// the order they were added (the serial run).
//
// Determinism is the caller's part: a task writes only its own result slot and reads only the
// results of the tasks it depends on (or waits for), and every computation it makes gives the same
// bits on any thread (docs/performance.md, "Studies on several cores": what the runtime shares and
// why it is safe). The graph then only changes when a task runs, never what it computes, so the
// results, written afterwards in the serial order, are identical for every N.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <vector>

namespace hhc::studies {

class TaskGraph {
 public:
  using Id = std::size_t;

  // Adds a task that starts after the tasks `after` (ids of tasks added before it) have finished;
  // returns its id (0, 1, ... in the order added: the serial order). With several threads a free
  // worker takes the ready task of highest `priority`, the earliest added among equals (a task on
  // a long chain of dependants should start first); with one thread priorities are ignored.
  Id add(std::function<void()> fn, std::vector<Id> after = {}, int priority = 0);

  // Runs every task on `jobs` threads (the calling thread and jobs - 1 std::threads; fewer if the
  // system cannot start more; jobs < 1 counts as 1) and returns when all have finished. If a task
  // throws, no further task starts, the running ones finish, and the exception of the earliest
  // added task that threw is rethrown (the one a serial run would have met first).
  void run(int jobs);

  // From inside a running task: returns once task `id` has finished, running it on this thread if
  // it has not started. Precondition: the tasks `id` depends on have finished (e.g. they are among
  // the waiting task's own dependencies), so the wait cannot deadlock; otherwise std::logic_error.
  // Throws (an internal exception that run() does not report) if `id` threw or was cancelled.
  void wait(Id id);

  std::size_t size() const { return tasks_.size(); }

 private:
  enum class State { pending, running, done, failed };
  struct Task {
    std::function<void()> fn;
    std::vector<Id> after;
    int priority = 0;
    State state = State::pending;
    std::exception_ptr error;
  };
  bool ready(const Task& t) const;  // under mutex_
  // The next task to start (under mutex_); size() when none is ready.
  Id next_ready() const;
  // Runs task `id`, already marked running, without the lock; takes the lock back to record it.
  void execute(Id id, std::unique_lock<std::mutex>& lock);
  void worker();

  std::vector<Task> tasks_;
  std::mutex mutex_;
  std::condition_variable changed_;
  bool serial_ = true;
  bool stop_ = false;  // a task threw: start nothing more
  std::size_t finished_ = 0;
};

}  // namespace hhc::studies
