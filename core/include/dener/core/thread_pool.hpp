// A fixed pool of worker threads for parallel_for over independent items (worlds of a batch).
// Items are split into contiguous ranges, one per thread (the calling thread owns range 0);
// each thread runs its own range from the front in blocks, then takes blocks from the back of
// the others' (work stealing). So a thread that is slower this step (a busier core, data
// further away, a late wake-up) hands its last blocks to one that is done, instead of the
// step waiting for it, while most items stay on the same thread from one call to the next.
// One job at a time: parallel_for must not be called from inside a job.
// Which thread runs an item never changes a result: items share no state.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <new>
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
  ItemFn() noexcept = default;  // calls nothing: only to be assigned
  template <class F>
    requires(!std::is_same_v<std::remove_cvref_t<F>, ItemFn> && std::is_invocable_v<F&, int64_t>)
  ItemFn(F&& fn) noexcept  // NOLINT(google-explicit-constructor): called with a lambda
      : callable_(const_cast<void*>(static_cast<const void*>(std::addressof(fn)))),
        call_([](void* c, int64_t i) { (*static_cast<std::remove_reference_t<F>*>(c))(i); }) {}
  void operator()(int64_t i) const { call_(callable_, i); }

 private:
  void* callable_ = nullptr;
  void (*call_)(void*, int64_t) = nullptr;
};

class ThreadPool {
 public:
  // n_threads <= 0: one per hardware thread.
  explicit ThreadPool(int32_t n_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int32_t size() const { return static_cast<int32_t>(workers_.size()) + 1; }

  // How long a thread spins for the next job (worker) or for the others to finish (caller)
  // before it sleeps: long enough to bridge the serial gap between two steps of a batch, short
  // enough that an idle pool gives its core back.
  static constexpr std::chrono::microseconds kSpin{50};

  // Calls fn(i) for i in [0, n). Rethrows the first exception a worker raised.
  //
  // A callable that is trivially copyable and fits kJobBytes (a lambda capturing references or
  // pointers) is first copied into the pool, on cache lines of its own: the workers read its
  // captures on every item, and on the caller's stack they would share a line with what the
  // caller writes on every item it runs (return addresses, spills). Whether they did
  // depended on where ASLR put the stack: a 256-world step on 2 threads took 71 or 91 µs from
  // one run to the next, and always 71 µs with ASLR off.
  template <class F>
  void parallel_for(int64_t n, const F& fn) {
    if constexpr (std::is_trivially_copyable_v<F> && sizeof(F) <= kJobBytes && alignof(F) <= kCacheLine) {
      const F* copy = ::new (static_cast<void*>(job_storage_)) F(fn);
      run(n, ItemFn(*copy));
    } else {
      run(n, ItemFn(fn));
    }
  }

 private:
  static constexpr size_t kCacheLine = 64;
  static constexpr size_t kJobBytes = 2 * kCacheLine;

  // Thread t's range of items not yet taken, [front, back), packed in one word so that the
  // owner (from the front) and a thief (from the back) take blocks by one compare-exchange.
  struct alignas(kCacheLine) Range {
    std::atomic<uint64_t> span{0};
  };

  void run(int64_t n, ItemFn fn);
  void worker_loop(int32_t index);
  // Runs thread `index`'s range, then steals from the others' until every range is empty.
  void run_items(const ItemFn& fn, int32_t index);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  // Written by the caller before generation_ is bumped, read by workers after they see it;
  // on cache lines that nothing else writes while a job runs (see parallel_for).
  alignas(kCacheLine) unsigned char job_storage_[kJobBytes];
  alignas(kCacheLine) ItemFn job_;
  int64_t grain_ = 1;                // items per block taken
  std::unique_ptr<Range[]> ranges_;  // one per thread
  std::exception_ptr error_;  // under mutex_
  // What the threads spin on, each on a line of its own: idle workers read generation_ while
  // the caller writes the job's lines above, and the caller reads pending_ while the workers
  // finish; sharing a line with what the other side writes would bounce it between the cores.
  alignas(kCacheLine) std::atomic<uint64_t> generation_{0};
  std::atomic<bool> stopping_{false};
  alignas(kCacheLine) std::atomic<int32_t> pending_{0};
  std::atomic<int32_t> sleeping_workers_{0};
  std::atomic<bool> caller_sleeping_{false};
};

}  // namespace dener::core
