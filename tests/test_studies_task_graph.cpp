// The pool of hhcsim run --jobs (hhc/studies/task_graph.hpp): serial order with one thread,
// dependencies with several, wait(), and the exception a serial run would meet first.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "hhc/studies/task_graph.hpp"

using hhc::studies::TaskGraph;

TEST(TaskGraph, OneJobRunsTheTasksInTheOrderAddedIgnoringPriorities) {
  TaskGraph g;
  std::vector<int> order;
  for (int i = 0; i < 6; ++i) g.add([&order, i] { order.push_back(i); }, {}, i % 2 ? 5 : 0);
  g.run(1);
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4, 5}));
}

TEST(TaskGraph, SeveralJobsRunEveryTaskOnceAfterItsDependencies) {
  // A layered graph: each task of layer l depends on two of layer l - 1; every task checks, when it
  // starts, that its dependencies have finished, and counts its runs.
  constexpr int kLayers = 6, kWidth = 8;
  TaskGraph g;
  std::vector<std::atomic<int>> runs(kLayers * kWidth);
  std::vector<std::atomic<bool>> finished(kLayers * kWidth);
  std::atomic<int> violations{0};
  std::atomic<int> concurrent{0}, most{0};
  for (int l = 0; l < kLayers; ++l)
    for (int w = 0; w < kWidth; ++w) {
      const int id = l * kWidth + w;
      std::vector<TaskGraph::Id> after;
      if (l > 0) after = {static_cast<TaskGraph::Id>((l - 1) * kWidth + w), static_cast<TaskGraph::Id>((l - 1) * kWidth + (w + 3) % kWidth)};
      g.add([&, id, after] {
        for (auto a : after)
          if (!finished[a]) ++violations;
        const int now = ++concurrent;
        for (int m = most; now > m && !most.compare_exchange_weak(m, now);) {
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        --concurrent;
        ++runs[static_cast<std::size_t>(id)];
        finished[static_cast<std::size_t>(id)] = true;
      }, after, w % 3);
    }
  g.run(4);
  EXPECT_EQ(violations, 0);
  for (const auto& r : runs) EXPECT_EQ(r, 1);
  EXPECT_LE(most, 4);  // never more tasks at once than jobs
}

TEST(TaskGraph, WaitRunsAReadyTaskThatHasNotStartedOnTheWaitingThread) {
  TaskGraph g;
  std::vector<int> order;
  TaskGraph::Id later = 0;
  g.add([&] {
    order.push_back(0);
    g.wait(later);  // not started yet (one job): runs here
    order.push_back(10);
  });
  later = g.add([&] { order.push_back(1); });
  g.run(1);
  EXPECT_EQ(order, (std::vector<int>{0, 1, 10}));  // task 1 ran once, inside task 0's wait
}

TEST(TaskGraph, WaitBlocksUntilARunningTaskFinishes) {
  // Task 1 waits for task 0 running on the other thread; it must see task 0's result.
  for (int trial = 0; trial < 20; ++trial) {
    TaskGraph g;
    int value = 0;
    std::atomic<bool> zero_started{false};
    const auto zero = g.add([&] {
      zero_started = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      value = 42;
    });
    int seen = -1;
    g.add([&] {
      g.wait(zero);
      seen = value;
    });
    g.run(2);
    EXPECT_EQ(seen, 42);
  }
}

TEST(TaskGraph, WaitingForATaskWithUnfinishedDependenciesIsALogicError) {
  TaskGraph g;
  TaskGraph::Id dependent = 0;
  g.add([&] { g.wait(dependent); });  // task 2 depends on task 1, which has not run
  const auto one = g.add([] {});
  dependent = g.add([] {}, {one});
  EXPECT_THROW(g.run(1), std::logic_error);
}

TEST(TaskGraph, TheEarliestTaskThatThrewIsRethrownAndItsDependantsDoNotRun) {
  for (int jobs : {1, 2, 3}) {
    TaskGraph g;
    std::atomic<bool> dependant_ran{false};
    const auto a = g.add([] { throw std::runtime_error("first"); });
    g.add([] {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      throw std::invalid_argument("second");
    });
    g.add([&] { dependant_ran = true; }, {a});
    try {
      g.run(jobs);
      ADD_FAILURE() << "no exception with " << jobs << " jobs";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "first") << jobs << " jobs";
    } catch (const std::exception& e) {
      ADD_FAILURE() << jobs << " jobs: " << e.what();
    }
    EXPECT_FALSE(dependant_ran) << jobs << " jobs";
  }
}

TEST(TaskGraph, AWaitOnATaskThatThrewEndsTheWaiterWithoutReplacingTheError) {
  for (int jobs : {1, 2}) {
    TaskGraph g;
    const auto bad = g.add([] {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      throw std::runtime_error("bad");
    });
    std::atomic<bool> after_wait{false};
    g.add([&] {
      g.wait(bad);
      after_wait = true;
    });
    try {
      g.run(jobs);
      ADD_FAILURE() << "no exception with " << jobs << " jobs";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "bad") << jobs << " jobs";
    }
    EXPECT_FALSE(after_wait) << jobs << " jobs";
  }
}

TEST(TaskGraph, ADependencyOnALaterTaskIsRefused) {
  TaskGraph g;
  g.add([] {});
  EXPECT_THROW(g.add([] {}, {1}), std::logic_error);
}
