// run_in_parallel (common/parallel_tasks.hpp): every task once, on the threads asked for,
// and the first failure stops what has not started and reaches the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "common/parallel_tasks.hpp"

namespace {

using soilprobe::run_in_parallel;

TEST(RunInParallel, EveryTaskRunsOnceOnTheThreadsAskedFor) {
  for (int threads : {1, 2, 3}) {
    std::vector<int> runs(40, 0);
    std::mutex mutex;
    std::set<std::thread::id> ids;
    run_in_parallel(runs.size(), threads, [&](std::size_t k) {
      // Long enough that every thread gets a task.
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      const std::lock_guard<std::mutex> lock(mutex);
      ++runs[k];
      ids.insert(std::this_thread::get_id());
    });
    for (std::size_t k = 0; k < runs.size(); ++k) EXPECT_EQ(runs[k], 1) << "task " << k;
    EXPECT_EQ(ids.size(), static_cast<std::size_t>(threads));
    EXPECT_EQ(ids.count(std::this_thread::get_id()), 1u) << "the caller is one of the threads";
  }
}

TEST(RunInParallel, OneThreadRunsTheTasksInOrder) {
  std::vector<std::size_t> order;
  run_in_parallel(5, 1, [&](std::size_t k) { order.push_back(k); });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  run_in_parallel(0, 2, [&](std::size_t) { ADD_FAILURE() << "no task to run"; });
}

TEST(RunInParallel, TheFirstFailureStopsNewTasksAndIsRethrown) {
  std::atomic<int> started{0};
  try {
    run_in_parallel(100, 1, [&](std::size_t k) {
      ++started;
      if (k == 3) throw std::runtime_error("task 3 failed");
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "task 3 failed");
  }
  EXPECT_EQ(started.load(), 4);
  started = 0;
  EXPECT_THROW(run_in_parallel(100, 2,
                               [&](std::size_t k) {
                                 ++started;
                                 if (k == 0) throw std::runtime_error("first");
                                 std::this_thread::sleep_for(std::chrono::milliseconds(1));
                               }),
               std::runtime_error);
  EXPECT_LT(started.load(), 100);
}

}  // namespace
