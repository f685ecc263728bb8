#include "spherelet/core/parallel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace spherelet {
namespace {

TEST(Parallel, WorkerCountIsBetweenOneAndEight) {
  EXPECT_GE(worker_count(), 1u);
  EXPECT_LE(worker_count(), 8u);
}

TEST(Parallel, RangesCoverEveryIndexExactlyOnceInOrder) {
  for (size_t n : {size_t{0}, size_t{1}, size_t{7}, size_t{100000}, size_t{1000003}}) {
    std::vector<int> seen(n, 0);
    std::mutex m;
    std::vector<std::pair<size_t, size_t>> ranges;
    parallel_for(
        n,
        [&](size_t begin, size_t end) {
          for (size_t i = begin; i < end; ++i) ++seen[i];
          const std::lock_guard<std::mutex> lock(m);
          ranges.emplace_back(begin, end);
        },
        1000);
    for (size_t i = 0; i < n; ++i) ASSERT_EQ(seen[i], 1) << n << " " << i;
    std::sort(ranges.begin(), ranges.end());
    size_t at = 0;
    for (const auto& [begin, end] : ranges) {
      EXPECT_EQ(begin, at);
      EXPECT_LT(begin, end);
      at = end;
    }
    EXPECT_EQ(at, n);
    EXPECT_LE(ranges.size(), worker_count());
  }
}

TEST(Parallel, ShortLoopsRunOnTheCallersThread) {
  const auto caller = std::this_thread::get_id();
  std::set<std::thread::id> threads;
  parallel_for(
      1000, [&](size_t, size_t) { threads.insert(std::this_thread::get_id()); }, 1000);
  EXPECT_EQ(threads, std::set<std::thread::id>{caller});
}

TEST(Parallel, ParallelForRethrowsAfterEveryRangeFinished) {
  std::atomic<size_t> done{0};
  EXPECT_THROW(parallel_for(
                   1 << 20,
                   [&](size_t begin, size_t end) {
                     done += end - begin;
                     if (begin == 0) throw std::runtime_error("first range fails");
                   },
                   1),
               std::runtime_error);
  EXPECT_EQ(done.load(), size_t{1} << 20);
}

TEST(Parallel, RunConcurrentlyRunsEveryTaskOnce) {
  std::vector<std::atomic<int>> runs(13);
  std::vector<std::function<void()>> tasks;
  for (size_t i = 0; i < runs.size(); ++i) tasks.emplace_back([&runs, i] { ++runs[i]; });
  run_concurrently(tasks);
  for (const auto& r : runs) EXPECT_EQ(r.load(), 1);
}

TEST(Parallel, RunConcurrentlyRethrowsATasksFailure) {
  std::vector<std::function<void()>> tasks{[] {}, [] { throw std::invalid_argument("bad"); }};
  EXPECT_THROW(run_concurrently(tasks), std::invalid_argument);
}

}  // namespace
}  // namespace spherelet
