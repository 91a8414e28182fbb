// The pool of hhcsim run --jobs: hhc/studies/task_graph.hpp.
#include "hhc/studies/task_graph.hpp"

#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

namespace hhc::studies {

namespace {
// Thrown by wait() when the task waited for threw or was never started (a task threw first).
struct Cancelled : std::exception {
  const char* what() const noexcept override { return "cancelled: an earlier task failed"; }
};
}  // namespace

TaskGraph::Id TaskGraph::add(std::function<void()> fn, std::vector<Id> after, int priority) {
  const Id id = tasks_.size();
  for (Id a : after)
    if (a >= id) throw std::logic_error("TaskGraph::add: task " + std::to_string(id) + " depends on a later task");
  Task t;
  t.fn = std::move(fn), t.after = std::move(after), t.priority = priority;
  tasks_.push_back(std::move(t));
  return id;
}

bool TaskGraph::ready(const Task& t) const {
  for (Id a : t.after)
    if (tasks_[a].state != State::done) return false;
  return true;
}

TaskGraph::Id TaskGraph::next_ready() const {
  Id best = tasks_.size();
  for (Id i = 0; i < tasks_.size(); ++i) {
    const Task& t = tasks_[i];
    if (t.state != State::pending || !ready(t)) continue;
    if (serial_) return i;  // the serial order
    if (best == tasks_.size() || t.priority > tasks_[best].priority) best = i;
  }
  return best;
}

void TaskGraph::execute(Id id, std::unique_lock<std::mutex>& lock) {
  tasks_[id].state = State::running;
  lock.unlock();
  std::exception_ptr error;
  bool cancelled = false;
  try {
    tasks_[id].fn();
  } catch (const Cancelled&) {
    cancelled = true;
  } catch (...) {
    error = std::current_exception();
  }
  lock.lock();
  Task& t = tasks_[id];
  t.state = error || cancelled ? State::failed : State::done;
  t.error = error;
  if (t.state == State::failed) stop_ = true;
  ++finished_;
  changed_.notify_all();
}

void TaskGraph::worker() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_ && finished_ < tasks_.size()) {
    const Id id = next_ready();
    if (id < tasks_.size())
      execute(id, lock);
    else
      changed_.wait(lock);  // a running task will finish (and notify)
  }
  changed_.notify_all();  // stop_: wake the other idle workers
}

void TaskGraph::run(int jobs) {
  serial_ = jobs <= 1;
  std::vector<std::thread> threads;
  for (int k = 1; k < jobs; ++k) {
    try {
      threads.emplace_back(&TaskGraph::worker, this);
    } catch (const std::system_error&) {
      break;  // no more threads: run on those there are
    }
  }
  worker();
  for (auto& t : threads) t.join();
  for (const Task& t : tasks_)
    if (t.error) std::rethrow_exception(t.error);
}

void TaskGraph::wait(Id id) {
  if (id >= tasks_.size()) throw std::logic_error("TaskGraph::wait: no task " + std::to_string(id));
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    const Task& t = tasks_[id];
    switch (t.state) {
      case State::done: return;
      case State::failed: throw Cancelled();
      case State::running: changed_.wait(lock); break;
      case State::pending:
        if (stop_) throw Cancelled();
        if (!ready(t))
          throw std::logic_error("TaskGraph::wait: task " + std::to_string(id) + " waits for unfinished dependencies");
        execute(id, lock);
        break;
    }
  }
}

}  // namespace hhc::studies
