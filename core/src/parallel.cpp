#include "spherelet/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>

namespace spherelet {
namespace {

// WebAssembly without pthreads has no threads to start (and may not catch the exception a failed
// start throws): everything runs on the caller's thread there.
#if defined(__EMSCRIPTEN__) && !defined(__EMSCRIPTEN_PTHREADS__)
constexpr bool kThreads = false;
#else
constexpr bool kThreads = true;
#endif

// Runs worker(k) for k in [0, workers), k = 0 on the caller's thread. A thread that cannot be
// started leaves its k to the caller, so the work is done either way.
void run_workers(unsigned workers, const std::function<void(unsigned)>& worker) {
  std::vector<std::thread> threads;
  std::vector<unsigned> inline_ks;
  std::exception_ptr first;
  std::mutex m;
  auto guarded = [&](unsigned k) {
    try {
      worker(k);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(m);
      if (!first) first = std::current_exception();
    }
  };
  for (unsigned k = 1; k < workers; ++k) {
    try {
      threads.emplace_back(guarded, k);
    } catch (const std::system_error&) {
      inline_ks.push_back(k);
    }
  }
  guarded(0);
  for (unsigned k : inline_ks) guarded(k);
  for (auto& t : threads) t.join();
  if (first) std::rethrow_exception(first);
}

}  // namespace

unsigned worker_count() {
  return std::clamp(std::thread::hardware_concurrency(), 1u, 8u);
}

void parallel_for(size_t n, const std::function<void(size_t, size_t)>& body, size_t grain) {
  if (n == 0) return;
  const size_t by_grain = std::max<size_t>(1, n / std::max<size_t>(grain, 1));
  const auto workers = static_cast<unsigned>(std::min<size_t>(worker_count(), by_grain));
  if (workers == 1) {
    body(0, n);
    return;
  }
  run_workers(workers, [&](unsigned k) {
    const size_t begin = n * k / workers, end = n * (k + 1) / workers;
    if (begin < end) body(begin, end);
  });
}

void run_concurrently(const std::vector<std::function<void()>>& tasks) {
  if (tasks.empty()) return;
  std::atomic<size_t> next{0};
  const auto workers = static_cast<unsigned>(std::min<size_t>(worker_count(), tasks.size()));
  run_workers(workers, [&](unsigned) {
    for (size_t i = next++; i < tasks.size(); i = next++) tasks[i]();
  });
}

}  // namespace spherelet
