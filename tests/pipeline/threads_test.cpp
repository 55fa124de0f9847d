// The worker pool: every index runs exactly once, for any worker count, with
// dynamic and with affine hand-out, also when calls follow each other; the
// calling thread is one of the executors.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "softvk/pipeline/threads.hpp"

namespace softvk {
namespace {

template <class Run>
void expectEveryIndexOnce(Run run, uint32_t count) {
  std::vector<std::atomic<int>> calls(count);
  run(count, [&](uint32_t i) { calls[i].fetch_add(1); });
  for (uint32_t i = 0; i < count; ++i) ASSERT_EQ(calls[i].load(), 1) << "index " << i << " of " << count;
}

TEST(WorkerPool, EveryIndexRunsOnceForAnyWorkerCount) {
  for (uint32_t workers : {0u, 1u, 2u, 5u}) {
    WorkerPool pool(workers);
    for (uint32_t count : {0u, 1u, 2u, 7u, 1000u}) {
      expectEveryIndexOnce([&](uint32_t n, auto&& fn) { pool.parallelFor(n, fn); }, count);
      expectEveryIndexOnce([&](uint32_t n, auto&& fn) { pool.parallelForAffine(n, fn); }, count);
    }
  }
}

// 0 and 1 worker: no pool thread, every index runs on the calling thread.
TEST(WorkerPool, OneWorkerIsTheCallingThread) {
  for (uint32_t workers : {0u, 1u}) {
    WorkerPool pool(workers);
    EXPECT_EQ(pool.workerCount(), workers);
    std::vector<std::thread::id> who(50);
    pool.parallelFor(50, [&](uint32_t i) { who[i] = std::this_thread::get_id(); });
    for (uint32_t i = 0; i < 50; ++i) ASSERT_EQ(who[i], std::this_thread::get_id()) << "index " << i << ", " << workers << " workers";
  }
}

// Affine hand-out: each worker starts on its own contiguous share; a worker
// that finishes early takes the rest of the others' shares, so a slow share
// does not hold the others back.
TEST(WorkerPool, AffineSharesAreContiguousAndShared) {
  WorkerPool pool(2);
  std::vector<std::thread::id> who(200);
  std::vector<uint32_t> order(200);
  std::atomic<uint32_t> sequence{0}, started{0};
  pool.parallelForAffine(200, [&](uint32_t i) {
    order[i] = sequence.fetch_add(1);
    who[i] = std::this_thread::get_id();
    if (i == 0 || i == 100) {
      // The two shares' first indices wait for each other: they can only both
      // start when two workers each took one (bounded wait: no hang).
      started.fetch_add(1);
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (started.load() < 2u && std::chrono::steady_clock::now() < until) std::this_thread::yield();
    } else if (i < 100) {
      std::this_thread::sleep_for(std::chrono::microseconds(100));  // the first share is slow
    }
  });
  EXPECT_EQ(started.load(), 2u);
  EXPECT_EQ(who[0], std::this_thread::get_id());  // the caller is executor 0: the first share is its own
  EXPECT_NE(who[0], who[100]);
  EXPECT_LT(order[100], order[1]);  // the second share started at its beginning, before index 1
  // The worker of the fast share finished it and helped with the slow one.
  uint32_t helped = 0;
  for (uint32_t i = 1; i < 100; ++i) helped += who[i] == who[100] ? 1 : 0;
  EXPECT_GT(helped, 0u);
}

// Calls in quick succession, of every kind and of few indices, while pool
// threads join late or not at all: every index of every call runs once, and
// no call's indices run in another call (each call counts into its own
// slots).
TEST(WorkerPool, ShortCallsInARowEachRunEveryIndexOnce) {
  for (uint32_t workers : {2u, 3u}) {
    WorkerPool pool(workers);
    std::vector<std::atomic<int>> calls(5 * 3000);
    for (uint32_t c = 0; c < 3000; ++c) {
      const uint32_t count = 1 + c % 5;
      std::atomic<int>* own = &calls[5 * c];
      switch (c % 3) {
        case 0: pool.parallelFor(count, [&](uint32_t i) { own[i].fetch_add(1); }); break;
        case 1: pool.parallelForAffine(count, [&](uint32_t i) { own[i].fetch_add(1); }); break;
        default: pool.parallelForAffineOnExecutors(count, [&](uint32_t i, uint32_t) { own[i].fetch_add(1); }); break;
      }
    }
    for (uint32_t c = 0; c < 3000; ++c) {
      for (uint32_t i = 0; i < 5; ++i) ASSERT_EQ(calls[5 * c + i].load(), i < 1 + c % 5 ? 1 : 0) << "call " << c << " index " << i;
    }
  }
}

// parallelForAffineOnExecutors: every index once, the executor in range,
// one thread per executor (0 being the caller) and never two indices on
// one executor at a time, so per-executor scratch needs no lock.
TEST(WorkerPool, ExecutorIndicesNameOneThreadEachAndNeverOverlap) {
  for (uint32_t workers : {0u, 1u, 2u, 5u}) {
    WorkerPool pool(workers);
    ASSERT_EQ(pool.executorCount(), std::max(workers, 1u));
    for (uint32_t round = 0; round < 3; ++round) {
      const uint32_t count = 500;
      std::vector<std::atomic<int>> calls(count);
      std::vector<std::atomic<int>> busy(pool.executorCount());
      std::vector<std::thread::id> thread(pool.executorCount());
      std::vector<std::thread::id> who(count);
      std::vector<uint32_t> executorOf(count);
      std::atomic<int> overlaps{0}, outOfRange{0};
      pool.parallelForAffineOnExecutors(count, [&](uint32_t i, uint32_t e) {
        calls[i].fetch_add(1);
        if (e >= pool.executorCount()) {
          outOfRange.fetch_add(1);
          return;
        }
        if (busy[e].fetch_add(1) != 0) overlaps.fetch_add(1);
        who[i] = std::this_thread::get_id();
        executorOf[i] = e;
        std::this_thread::sleep_for(std::chrono::microseconds(i % 7 == 0 ? 20 : 0));
        busy[e].fetch_sub(1);
      });
      ASSERT_EQ(outOfRange.load(), 0);
      EXPECT_EQ(overlaps.load(), 0);
      for (uint32_t i = 0; i < count; ++i) {
        ASSERT_EQ(calls[i].load(), 1) << "index " << i;
        const uint32_t e = executorOf[i];
        if (thread[e] == std::thread::id{}) thread[e] = who[i];
        ASSERT_EQ(thread[e], who[i]) << "executor " << e << " ran on two threads";
        ASSERT_EQ(who[i] == std::this_thread::get_id(), e == 0) << "executor " << e << ": 0 is the caller, the others pool threads";
      }
    }
  }
}

}  // namespace
}  // namespace softvk
