// B independent worlds stepped in parallel into caller-owned contiguous buffers.
// World b draws from its own seed stream derive_seed(seed, b), so results do not depend on
// the number of threads.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "dener/core/thread_pool.hpp"
#include "dener/core/world.hpp"

namespace dener::core {

// The options of a vector environment, one row per field of dener_vecenv_config (field.hpp).
// clang-format off
#define DENER_VECENV_FIELDS(X) \
  X(int32_t, n_worlds, 1, 1, 65536, closed, kNoNames, "B: worlds stepped together") \
  X(int32_t, n_threads, 0, 0, 1024, closed, kNoNames, "worker threads (0 = one per core); results do not depend on it") \
  X(bool, auto_reset, true, 0, 0, any, kNoNames, "reset a world inside step when its episode ends")
// clang-format on

struct VecEnvOptions {
  DENER_VECENV_FIELDS(DENER_FIELD_MEMBER)
};

// Throws dener::Error(invalid_argument) naming the first offending field.
void validate(const VecEnvOptions& opts);

// Output buffers of one step; any pointer may be null. Row layouts as in dener.h.
struct VecStepOutput {
  double* obs = nullptr;        // [B][A][obs_stride]
  double* rewards = nullptr;    // [B][A]
  double* terms = nullptr;      // [B][A][kRewardTerms]
  uint8_t* done = nullptr;      // [B]
  double* final_obs = nullptr;  // [B][A][obs_stride], before auto-reset
};

class VecEnv {
 public:
  VecEnv(const WorldConfig& cfg, const VecEnvOptions& opts);

  int32_t n_worlds() const { return static_cast<int32_t>(worlds_.size()); }
  int32_t n_threads() const { return pool_.size(); }
  // The worker threads, for work between steps (a Trainer's update rounds).
  ThreadPool& pool() { return pool_; }
  World& world(int32_t b) { return worlds_[static_cast<size_t>(b)]; }
  const World& world(int32_t b) const { return worlds_[static_cast<size_t>(b)]; }
  int32_t n_agents() const { return worlds_.front().n_agents(); }
  int32_t obs_stride() const { return worlds_.front().obs_stride(); }
  const VecEnvOptions& options() const { return opts_; }

  void reset(uint64_t seed, double* obs);
  // actions [B][A][2], every value finite (checked before any world moves).
  void step(const double* actions, const VecStepOutput& out);

 private:
  VecEnvOptions opts_;
  std::vector<World> worlds_;
  ThreadPool pool_;
};

}  // namespace dener::core
