// The replay buffer: a ring of transitions in contiguous float32 arrays, one row per
// transition. Sampling draws indices (it never shuffles the buffer), so the cost of an update
// round does not depend on how full the buffer is. Storage is reserved once, up front; pages
// are touched only as they fill.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "dener/core/rng.hpp"

namespace dener::core::learn::maddpg {

struct ReplayShape {
  int32_t obs_len = 0;    // n_agents * obs_stride
  int32_t act_len = 0;    // n_agents * 2
  int32_t rew_len = 0;    // n_agents
  int32_t state_len = 0;  // critic state (0 when the critic reads observations)
};

class ReplayBuffer {
 public:
  ReplayBuffer(int64_t capacity, const ReplayShape& shape);

  const ReplayShape& shape() const { return shape_; }
  int64_t capacity() const { return capacity_; }
  int64_t size() const { return size_; }
  int64_t next() const { return next_; }  // the row the next add writes

  // Stores one transition (converted to float32). state/next_state may be null when
  // shape.state_len is 0.
  void add(const double* obs, const double* act, const double* rew, const double* next_obs,
           const double* state, const double* next_state, bool done);

  // batch indices uniform over the stored rows (with replacement, as openai/maddpg).
  void sample(Rng& rng, int32_t batch, std::vector<int64_t>& out) const;

  const float* obs(int64_t i) const { return obs_.get() + i * shape_.obs_len; }
  const float* next_obs(int64_t i) const { return next_obs_.get() + i * shape_.obs_len; }
  const float* act(int64_t i) const { return act_.get() + i * shape_.act_len; }
  const float* rew(int64_t i) const { return rew_.get() + i * shape_.rew_len; }
  const float* state(int64_t i) const { return state_.get() + i * shape_.state_len; }
  const float* next_state(int64_t i) const { return next_state_.get() + i * shape_.state_len; }
  float done(int64_t i) const { return done_[static_cast<size_t>(i)]; }

  // Raw rows for checkpoints: field f in {obs, next_obs, act, rew, state, next_state, done}.
  float* raw_obs() { return obs_.get(); }
  float* raw_next_obs() { return next_obs_.get(); }
  float* raw_act() { return act_.get(); }
  float* raw_rew() { return rew_.get(); }
  float* raw_state() { return state_.get(); }
  float* raw_next_state() { return next_state_.get(); }
  float* raw_done() { return done_.get(); }
  const float* raw_obs() const { return obs_.get(); }
  const float* raw_next_obs() const { return next_obs_.get(); }
  const float* raw_act() const { return act_.get(); }
  const float* raw_rew() const { return rew_.get(); }
  const float* raw_state() const { return state_.get(); }
  const float* raw_next_state() const { return next_state_.get(); }
  const float* raw_done() const { return done_.get(); }
  void restore_cursor(int64_t size, int64_t next);

 private:
  int64_t capacity_;
  ReplayShape shape_;
  int64_t size_ = 0, next_ = 0;
  // new float[] leaves the memory uninitialised: a 1e6-row buffer costs nothing until used.
  std::unique_ptr<float[]> obs_, next_obs_, act_, rew_, state_, next_state_, done_;
};

}  // namespace dener::core::learn::maddpg
