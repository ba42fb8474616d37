#include "dener/core/learn/maddpg/replay.hpp"

#include <string>

#include "dener/core/error.hpp"

namespace dener::core::learn::maddpg {
namespace {

std::unique_ptr<float[]> rows(int64_t capacity, int32_t len) {
  if (len == 0) return nullptr;
  return std::unique_ptr<float[]>(new float[static_cast<size_t>(capacity) * static_cast<size_t>(len)]);
}

void put(float* dst, const double* src, int32_t n) {
  for (int32_t k = 0; k < n; ++k) dst[k] = static_cast<float>(src[k]);
}

}  // namespace

ReplayBuffer::ReplayBuffer(int64_t capacity, const ReplayShape& shape)
    : capacity_(capacity),
      shape_(shape),
      obs_(rows(capacity, shape.obs_len)),
      next_obs_(rows(capacity, shape.obs_len)),
      act_(rows(capacity, shape.act_len)),
      rew_(rows(capacity, shape.rew_len)),
      state_(rows(capacity, shape.state_len)),
      next_state_(rows(capacity, shape.state_len)),
      done_(rows(capacity, 1)) {}

void ReplayBuffer::add(const double* obs, const double* act, const double* rew, const double* next_obs,
                       const double* state, const double* next_state, bool done) {
  const int64_t i = next_;
  put(obs_.get() + i * shape_.obs_len, obs, shape_.obs_len);
  put(next_obs_.get() + i * shape_.obs_len, next_obs, shape_.obs_len);
  put(act_.get() + i * shape_.act_len, act, shape_.act_len);
  put(rew_.get() + i * shape_.rew_len, rew, shape_.rew_len);
  if (shape_.state_len > 0) {
    put(state_.get() + i * shape_.state_len, state, shape_.state_len);
    put(next_state_.get() + i * shape_.state_len, next_state, shape_.state_len);
  }
  done_[static_cast<size_t>(i)] = done ? 1.0f : 0.0f;
  next_ = (next_ + 1) % capacity_;
  if (size_ < capacity_) ++size_;
}

void ReplayBuffer::sample(Rng& rng, int32_t batch, std::vector<int64_t>& out) const {
  if (size_ == 0) fail(Errc::state, "replay buffer is empty");
  out.resize(static_cast<size_t>(batch));
  for (auto& i : out) i = static_cast<int64_t>(rng.next_u64() % static_cast<uint64_t>(size_));
}

void ReplayBuffer::restore_cursor(int64_t size, int64_t next) {
  if (size < 0 || size > capacity_ || next < 0 || next >= capacity_ || (size < capacity_ && next != size))
    fail(Errc::format, "replay cursor (size " + std::to_string(size) + ", next " + std::to_string(next) +
                           ") does not fit a buffer of capacity " + std::to_string(capacity_));
  size_ = size;
  next_ = next;
}

}  // namespace dener::core::learn::maddpg
