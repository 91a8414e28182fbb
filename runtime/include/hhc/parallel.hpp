// Data parallelism inside one analysis (docs/performance.md "Threads inside one analysis"): a fixed
// partition of an index range over a few std::threads, for loops whose iterations are independent
// and write only their own slots (the collocation or table azimuths of a response, the column blocks
// of a transition matrix, the azimuths of the hub loads, the perturbed responses of a transfer
// matrix). The partition depends only on the count and the thread count, and every iteration
// computes the same bits on any thread, so the results are those of the serial loop for every
// thread count; whatever is summed over the iterations is summed afterwards, in the serial order.
//
// The independent studies of `hhcsim run --jobs N` use hhc::studies::TaskGraph instead; inside
// such a job the analyses run with one thread (the jobs already use the cores).
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <system_error>
#include <thread>
#include <vector>

#ifdef __linux__
#include <sched.h>
#endif

namespace hhc {

// The hardware threads this process may run on: the CPUs of its affinity mask on Linux (so
// `taskset` and a container's CPU set count), else std::thread::hardware_concurrency; 1 if it
// cannot tell.
inline int hardware_threads() {
#ifdef __linux__
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
#endif
  const unsigned h = std::thread::hardware_concurrency();
  return h == 0 ? 1 : static_cast<int>(h);
}

// How many ranges parallel_ranges has run on threads of its own since the process started (for the
// tests: that a threaded path did run on another thread).
inline std::atomic<long>& worker_ranges_run() {
  static std::atomic<long> n{0};
  return n;
}

// The boundaries of `parts` contiguous ranges of [0, count): range p is [b[p], b[p + 1]), each a
// multiple of `align` long except the last (align >= 1; fewer ranges when count is small, never an
// empty one). The same for a given (count, parts, align) on any machine.
inline std::vector<int> partition(int count, int parts, int align = 1) {
  align = std::max(align, 1);
  parts = std::max(1, std::min(parts, (count + align - 1) / align));
  std::vector<int> b{0};
  for (int p = 1; p < parts; ++p) {
    const int cut = static_cast<int>((static_cast<long long>(count) * p / parts + align / 2) / align * align);
    if (cut > b.back() && cut < count) b.push_back(cut);
  }
  b.push_back(count);
  return b;
}

// fn(begin, end) for the ranges of partition(count, threads, align): the first on the calling
// thread, each other on its own std::thread (run serially if a thread cannot be started). Returns
// when all have finished; if any threw, rethrows the exception of the lowest range that threw (the
// one a serial loop would have met first).
inline void parallel_ranges(int threads, int count, const std::function<void(int, int)>& fn, int align = 1) {
  if (count <= 0) return;
  const std::vector<int> b = partition(count, std::max(threads, 1), align);
  const std::size_t parts = b.size() - 1;
  if (parts == 1) {
    fn(0, count);
    return;
  }
  std::vector<std::exception_ptr> error(parts);
  auto run = [&](std::size_t p) {
    try {
      fn(b[p], b[p + 1]);
    } catch (...) {
      error[p] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  std::vector<std::size_t> serial;
  pool.reserve(parts);  // no allocation once a thread runs (a throw would destroy a joinable thread)
  serial.reserve(parts);
  for (std::size_t p = 1; p < parts; ++p) {
    try {
      pool.emplace_back([&run, p] {
        ++worker_ranges_run();
        run(p);
      });
    } catch (const std::system_error&) {
      serial.push_back(p);
    }
  }
  run(0);
  for (std::size_t p : serial) run(p);
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : error)
    if (e) std::rethrow_exception(e);
}

// fn(i) for every i of [0, count), over the ranges of parallel_ranges.
inline void parallel_for(int threads, int count, const std::function<void(int)>& fn) {
  parallel_ranges(threads, count, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) fn(i);
  });
}

}  // namespace hhc
