// ThreadPool: every item runs exactly once, on every hand-off path (a spinning worker, one that
// went to sleep after an idle gap longer than kSpin, a caller that sleeps while a worker is
// still busy, a thread that steals another's items), and exceptions reach the caller without
// losing the pool.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "dener/core/thread_pool.hpp"

namespace {

using dener::core::ThreadPool;

// Runs parallel_for over n items and checks each ran once.
void expect_each_once(ThreadPool& pool, int64_t n) {
  std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
  pool.parallel_for(n, [&](int64_t i) { hits[static_cast<size_t>(i)].fetch_add(1); });
  for (int64_t i = 0; i < n; ++i) ASSERT_EQ(hits[static_cast<size_t>(i)].load(), 1) << "item " << i << " of " << n;
}

TEST(ThreadPool, BackToBackCallsRunEveryItemOnce) {
  for (int32_t threads : {1, 2, 3, 5}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.size(), threads);
    for (int round = 0; round < 2000; ++round) expect_each_once(pool, 1 + round % 37);
  }
}

TEST(ThreadPool, WorkersThatFellAsleepAreWoken) {
  ThreadPool pool(3);
  for (int round = 0; round < 20; ++round) {
    // Longer than the spin budget: the workers are asleep on the condition variable.
    std::this_thread::sleep_for(ThreadPool::kSpin * 4);
    expect_each_once(pool, 64);
  }
}

TEST(ThreadPool, CallerWaitsForASlowWorker) {
  // The worker's item outlasts the caller's spin, so the caller sleeps. The caller's item waits
  // until the worker has its own, so that the caller cannot steal it.
  ThreadPool pool(2);
  for (int round = 0; round < 10; ++round) {
    std::atomic<int> done{0};
    std::atomic<bool> worker_started{false};
    pool.parallel_for(2, [&](int64_t i) {
      if (i == 1) {
        worker_started.store(true);
        std::this_thread::sleep_for(ThreadPool::kSpin * 10);
      } else {
        while (!worker_started.load()) std::this_thread::yield();
      }
      done.fetch_add(1);
    });
    EXPECT_EQ(done.load(), 2);
  }
}

// A thread held up in one item leaves the rest of its range to the others: the worker's first
// item (10) returns only once items 11..19, the rest of the worker's range, have run, which
// only the caller can do, by stealing them. Without stealing it would time out.
TEST(ThreadPool, AThreadHeldUpLeavesTheRestOfItsRangeToTheOthers) {
  ThreadPool pool(2);
  for (int round = 0; round < 5; ++round) {
    std::vector<std::atomic<int>> hits(20);
    std::vector<std::thread::id> ran_on(20);
    std::atomic<int> rest_done{0};
    std::atomic<bool> timed_out{false};
    pool.parallel_for(20, [&](int64_t i) {
      ran_on[static_cast<size_t>(i)] = std::this_thread::get_id();
      if (i < 10) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // the worker starts meanwhile
      if (i == 10) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
        while (rest_done.load() < 9 && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
        if (rest_done.load() < 9) timed_out.store(true);
      }
      if (i > 10) rest_done.fetch_add(1);
      hits[static_cast<size_t>(i)].fetch_add(1);
    });
    EXPECT_FALSE(timed_out.load()) << "item 10 waited 5 s for items 11..19: nobody took them";
    for (size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i].load(), 1) << "item " << i;
    int stolen = 0;
    for (size_t i = 11; i < 20; ++i) stolen += ran_on[i] == std::this_thread::get_id() ? 1 : 0;
    EXPECT_GT(stolen, 0) << "no item of the worker's range ran on the caller";
  }
}

TEST(ThreadPool, ExceptionsReachTheCallerAndThePoolStaysUsable) {
  ThreadPool pool(2);
  for (int64_t bad : {0, 99}) {  // in the caller's range, in the worker's
    EXPECT_THROW(pool.parallel_for(100,
                                   [bad](int64_t i) {
                                     if (i == bad) throw std::runtime_error("item failed");
                                   }),
                 std::runtime_error);
    expect_each_once(pool, 100);
  }
}

TEST(ThreadPool, EmptyAndSingleItemJobs) {
  ThreadPool pool(2);
  int calls = 0;
  pool.parallel_for(0, [&](int64_t) { ++calls; });
  EXPECT_EQ(calls, 0);
  pool.parallel_for(1, [&](int64_t i) { calls += static_cast<int>(i) + 1; });
  EXPECT_EQ(calls, 1);
}

// Small trivially copyable callables run from the pool's own copy; the others (too big, or
// owning, as a capture of a std::string by value) from the caller's object. Both paths run
// every item once and see the callable's state.
TEST(ThreadPool, CallablesThePoolCannotCopyRunToo) {
  ThreadPool pool(2);
  std::vector<std::atomic<int>> hits(50);
  const std::string tag = "a string long enough to be on the heap, not in the small buffer";
  pool.parallel_for(50, [tag, &hits](int64_t i) {
    if (tag.size() > 10) hits[static_cast<size_t>(i)].fetch_add(1);
  });
  std::array<int64_t, 40> offsets{};  // 320 bytes: past the pool's copy
  offsets[39] = 1;
  pool.parallel_for(50, [offsets, &hits](int64_t i) { hits[static_cast<size_t>(i)].fetch_add(static_cast<int>(offsets[39])); });
  for (size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i].load(), 2) << "item " << i;
}

// parallel_for takes its callable by reference (ItemFn), never copying it to the heap as a
// std::function would past its small buffer: a 128-byte capture allocates nothing.
TEST(ThreadPool, ParallelForAllocatesNothingWhateverTheCallableCaptures) {
  if (!dener_test::alloc_counter_available()) GTEST_SKIP() << "no allocation counter on this platform";
  ThreadPool pool(2);
  std::array<double, 16> weights{};
  for (size_t i = 0; i < weights.size(); ++i) weights[i] = static_cast<double>(i);
  std::vector<double> out(64);
  const auto job = [weights, &out](int64_t i) {
    out[static_cast<size_t>(i)] = weights[static_cast<size_t>(i) % weights.size()] * 2.0;
  };
  pool.parallel_for(64, job);  // the worker has started
  const int64_t allocations = dener_test::allocations_during([&] {
    for (int round = 0; round < 200; ++round) pool.parallel_for(64, job);
  });
  EXPECT_EQ(allocations, 0) << dener_test::alloc_counter_kind();
  for (size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], 2.0 * static_cast<double>(i % 16));
}

}  // namespace
