// The allocation counter (alloc_counter.hpp) itself: the allocation tests elsewhere prove
// something only if it sees malloc, operator new and allocations on other threads.
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <atomic>
#include <thread>

#include "alloc_counter.hpp"

namespace {

TEST(AllocCounter, SeesMallocNewAndOtherThreads) {
  if (!dener_test::alloc_counter_available()) GTEST_SKIP() << "no allocation counter on this platform";
  std::thread other;  // created outside the window: starting a thread allocates its state
  int64_t direct = -1, with_thread = -1, after = -1;
  {
    const dener_test::CountAllocations counting;
    void* volatile probe = std::malloc(64);
    auto* volatile boxed = new int(5);
    direct = counting.count();
    std::free(probe);
    delete boxed;
  }
  {
    std::atomic<bool> go{false}, done{false};
    other = std::thread([&] {
      while (!go.load()) std::this_thread::yield();
      auto* volatile p = new double[32];
      delete[] p;
      done.store(true);
    });
    const dener_test::CountAllocations counting;
    go.store(true);
    while (!done.load()) std::this_thread::yield();
    with_thread = counting.count();
  }
  other.join();
  {
    const dener_test::CountAllocations counting;
    after = counting.count();  // a new window starts from zero
  }
  EXPECT_GE(direct, 2) << dener_test::alloc_counter_kind() << " does not see malloc and new";
  EXPECT_GE(with_thread, 1) << dener_test::alloc_counter_kind() << " does not see another thread's allocation";
  EXPECT_EQ(after, 0);
}

}  // namespace
