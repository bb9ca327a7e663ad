// ParallelFor / ParallelRows: every task exactly once, on the threads asked for, the first exception back in the
// caller (and the process intact), and results independent of the thread count.
#include "stereorig/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace stereorig {
namespace {

TEST(ParallelFor, RunsEveryTaskOnce) {
  for (int threads : {0, 1, 2, 3, 16}) {
    std::vector<std::atomic<int>> runs(1000);
    ParallelFor(1000, threads, [&](int i) { ++runs[static_cast<std::size_t>(i)]; });
    for (const auto& r : runs) ASSERT_EQ(r.load(), 1) << "threads " << threads;
  }
  ParallelFor(0, 4, [](int) { FAIL() << "no task for n = 0"; });
}

TEST(ParallelFor, UsesTheThreadsAskedFor) {
  std::mutex m;
  std::set<std::thread::id> seen;
  std::atomic<int> inside{0};
  ParallelFor(8, 4, [&](int) {
    ++inside;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (inside.load() < 4 && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();  // 4 at once
    std::lock_guard<std::mutex> lock(m);
    seen.insert(std::this_thread::get_id());
  });
  EXPECT_EQ(seen.size(), 4u);
  EXPECT_GE(ThreadCount(0), 1);
  EXPECT_EQ(ThreadCount(3), 3);
}

TEST(ParallelFor, TheFirstExceptionReachesTheCaller) {
  std::atomic<int> ran{0};
  EXPECT_THROW(ParallelFor(10000, 2,
                           [&](int i) {
                             ++ran;
                             if (i == 5) throw std::runtime_error("task 5");
                           }),
               std::runtime_error);
  EXPECT_LT(ran.load(), 10000);  // the handing out stopped
  // The pool is gone and nothing is left running: the next loop works as usual.
  std::atomic<int> again{0};
  ParallelFor(100, 2, [&](int) { ++again; });
  EXPECT_EQ(again.load(), 100);
}

TEST(ParallelRows, BandsDoNotDependOnTheThreadCount) {
  auto bands = [](int threads) {
    std::mutex m;
    std::set<std::pair<int, int>> out;
    ParallelRows(
        101, threads,
        [&](int y0, int y1) {
          std::lock_guard<std::mutex> lock(m);
          out.insert({y0, y1});
        },
        8);
    return out;
  };
  const auto one = bands(1);
  EXPECT_EQ(one.size(), 13u);
  EXPECT_EQ(*one.rbegin(), std::make_pair(96, 101));
  EXPECT_EQ(bands(2), one);
  EXPECT_EQ(bands(7), one);
}

}  // namespace
}  // namespace stereorig
