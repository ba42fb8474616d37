#include "dener/core/thread_pool.hpp"

#include <algorithm>
#include <chrono>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace dener::core {
namespace {

void run_chunk(const ItemFn& fn, int64_t n, int32_t chunk, int32_t chunks) {
  const int64_t begin = n * chunk / chunks, end = n * (chunk + 1) / chunks;
  for (int64_t i = begin; i < end; ++i) fn(i);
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
void ThreadPool::run(int64_t n, ItemFn fn) {
  if (n <= 0) return;
  const int32_t chunks = size();
  if (chunks == 1 || n == 1) {
    for (int64_t i = 0; i < n; ++i) fn(i);
    return;
  }
  job_ = fn;
  job_n_ = n;
  error_ = nullptr;
  pending_.store(static_cast<int32_t>(workers_.size()));
  generation_.fetch_add(1);
  if (sleeping_workers_.load() > 0) {
    { std::lock_guard<std::mutex> lock(mutex_); }
    start_cv_.notify_all();
  }
  std::exception_ptr mine;
  try {
    run_chunk(fn, n, 0, chunks);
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
      run_chunk(job, job_n_, index, size());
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
