// A fixed pool of worker threads for parallel_for over independent items (worlds of a batch).
// Items are split into contiguous chunks, one per thread; the calling thread runs chunk 0.
// Which thread runs an item never changes a result: items share no state.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace dener::core {

// A non-owning reference to a callable fn(int64_t item): what parallel_for runs. Unlike
// std::function it never allocates, whatever the callable captures (a vecenv step's lambda
// captures eight references, past std::function's 16-byte buffer: one malloc per step). It
// must not outlive the callable, which parallel_for's argument never does.
class ItemFn {
 public:
  template <class F>
    requires(!std::is_same_v<std::remove_cvref_t<F>, ItemFn> && std::is_invocable_v<F&, int64_t>)
  ItemFn(F&& fn) noexcept  // NOLINT(google-explicit-constructor): called with a lambda
      : callable_(const_cast<void*>(static_cast<const void*>(std::addressof(fn)))),
        call_([](void* c, int64_t i) { (*static_cast<std::remove_reference_t<F>*>(c))(i); }) {}
  void operator()(int64_t i) const { call_(callable_, i); }

 private:
  void* callable_;
  void (*call_)(void*, int64_t);
};

class ThreadPool {
 public:
  // n_threads <= 0: one per hardware thread.
  explicit ThreadPool(int32_t n_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int32_t size() const { return static_cast<int32_t>(workers_.size()) + 1; }

  // How long a thread spins for the next job (worker) or the last chunk (caller) before it
  // sleeps: long enough to bridge the serial gap between two steps of a batch, short enough
  // that an idle pool gives its core back.
  static constexpr std::chrono::microseconds kSpin{50};

  // Calls fn(i) for i in [0, n). Rethrows the first exception a worker raised.
  void parallel_for(int64_t n, ItemFn fn);

 private:
  void worker_loop(int32_t index);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  // Written by the caller before generation_ is bumped, read by workers after they see it.
  const ItemFn* job_ = nullptr;
  int64_t job_n_ = 0;
  std::exception_ptr error_;  // under mutex_
  std::atomic<uint64_t> generation_{0};
  std::atomic<int32_t> pending_{0};
  std::atomic<int32_t> sleeping_workers_{0};
  std::atomic<bool> caller_sleeping_{false};
  std::atomic<bool> stopping_{false};
};

}  // namespace dener::core
