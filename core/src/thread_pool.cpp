#include "dener/core/thread_pool.hpp"

#include <algorithm>
#include <chrono>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace dener::core {
namespace {

constexpr uint64_t pack(uint64_t front, uint64_t back) { return front | back << 32; }
constexpr uint64_t front_of(uint64_t span) { return span & 0xffffffffu; }
constexpr uint64_t back_of(uint64_t span) { return span >> 32; }

// Takes up to `grain` items from the front (own range) or the back (stealing) of `range`:
// true with [begin, end) set, false once it is empty. (Blocks shrinking near a range's end cut
// the caller's final wait from about 3 to 1 µs in a 256-world step, but not the step: the
// threads' own ranges took as much longer, so the blocks stay fixed.)
bool take(std::atomic<uint64_t>& range, uint64_t grain, bool from_front, int64_t& begin, int64_t& end) {
  uint64_t span = range.load(std::memory_order_relaxed);
  for (;;) {
    const uint64_t f = front_of(span), b = back_of(span);
    if (f >= b) return false;
    const uint64_t k = std::min(grain, b - f);
    const uint64_t next = from_front ? pack(f + k, b) : pack(f, b - k);
    if (range.compare_exchange_weak(span, next, std::memory_order_acq_rel, std::memory_order_relaxed)) {
      begin = static_cast<int64_t>(from_front ? f : b - k);
      end = static_cast<int64_t>(from_front ? f + k : b);
      return true;
    }
  }
}

void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// Spins until done() or the spin budget is used up; true if done() became true.
template <class Done>
bool spin_until(Done done) {
  const auto deadline = std::chrono::steady_clock::now() + ThreadPool::kSpin;
  for (int i = 0;; ++i) {
    if (done()) return true;
    cpu_relax();
    if ((i & 63) == 63 && std::chrono::steady_clock::now() >= deadline) return done();
  }
}

}  // namespace

ThreadPool::ThreadPool(int32_t n_threads) {
  if (n_threads <= 0) n_threads = static_cast<int32_t>(std::max(1u, std::thread::hardware_concurrency()));
  ranges_ = std::make_unique<Range[]>(static_cast<size_t>(n_threads));
  workers_.reserve(static_cast<size_t>(n_threads - 1));
  for (int32_t i = 1; i < n_threads; ++i) workers_.emplace_back([this, i] { worker_loop(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_.store(true);
  }
  start_cv_.notify_all();
  for (auto& t : workers_) t.join();
}

// The hand-offs spin for up to kSpin before sleeping on a condition variable: waking a sleeping
// thread costs ~10 µs in this VM, a sixth of a 256-world step. The sleeper count is read after
// the generation/pending store (both seq_cst) and incremented before the sleeper's last check, so
// either the sleeper sees the new value or the waker sees the sleeper and notifies under the lock.
//
// Blocks are a sixteenth of a thread's share, so that stealing evens out the threads' last few
// percent while the owner's compare-exchanges (uncontended, on its own cache line) stay ~16 a call.
void ThreadPool::run(int64_t n, ItemFn fn) {
  if (n <= 0) return;
  const int32_t threads = size();
  if (threads == 1 || n == 1 || n > int64_t{0xffffffff}) {  // one thread, or past the packed range
    for (int64_t i = 0; i < n; ++i) fn(i);
    return;
  }
  job_ = fn;
  grain_ = std::max<int64_t>(1, n / threads / 16);
  for (int32_t t = 0; t < threads; ++t)
    ranges_[static_cast<size_t>(t)].span.store(pack(static_cast<uint64_t>(n * t / threads),
                                                    static_cast<uint64_t>(n * (t + 1) / threads)),
                                               std::memory_order_relaxed);
  error_ = nullptr;
  pending_.store(static_cast<int32_t>(workers_.size()));
  generation_.fetch_add(1);
  if (sleeping_workers_.load() > 0) {
    { std::lock_guard<std::mutex> lock(mutex_); }
    start_cv_.notify_all();
  }
  std::exception_ptr mine;
  try {
    run_items(fn, 0);
  } catch (...) {
    mine = std::current_exception();
  }
  if (!spin_until([this] { return pending_.load() == 0; })) {
    std::unique_lock<std::mutex> lock(mutex_);
    caller_sleeping_.store(true);
    done_cv_.wait(lock, [this] { return pending_.load() == 0; });
    caller_sleeping_.store(false);
  }
  if (mine) std::rethrow_exception(mine);
  if (error_) std::rethrow_exception(error_);
}

// An exception ends this thread's part of the job (its block and later ones); the other
// threads take what is left, and the caller rethrows it.
void ThreadPool::run_items(const ItemFn& fn, int32_t index) {
  const int32_t threads = size();
  const auto grain = static_cast<uint64_t>(grain_);
  int64_t begin = 0, end = 0;
  for (int32_t k = 0; k < threads; ++k) {
    auto& range = ranges_[static_cast<size_t>((index + k) % threads)].span;
    while (take(range, grain, k == 0, begin, end))
      for (int64_t i = begin; i < end; ++i) fn(i);
  }
}

void ThreadPool::worker_loop(int32_t index) {
  uint64_t seen = 0;
  for (;;) {
    const auto started = [&] { return stopping_.load() || generation_.load() != seen; };
    if (!spin_until(started)) {
      std::unique_lock<std::mutex> lock(mutex_);
      sleeping_workers_.fetch_add(1);
      start_cv_.wait(lock, started);
      sleeping_workers_.fetch_sub(1);
    }
    if (stopping_.load()) return;
    seen = generation_.load();
    std::exception_ptr err;
    const ItemFn job = job_;  // the two pointers in registers, not read from job_ per item
    try {
      run_items(job, index);
    } catch (...) {
      err = std::current_exception();
    }
    if (err) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = err;
    }
    if (pending_.fetch_sub(1) == 1 && caller_sleeping_.load()) {
      { std::lock_guard<std::mutex> lock(mutex_); }
      done_cv_.notify_one();
    }
  }
}

}  // namespace dener::core
