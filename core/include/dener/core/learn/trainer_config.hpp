// The learner's configuration. Defaults are openai/maddpg's (documented in dener.h,
// dener_trainer_config).
#pragma once

#include <cstdint>

namespace dener::core::learn {

enum class CriticInput : int32_t { state = 0, obs = 1 };
enum class Algorithm : int32_t { maddpg = 0 };

struct TrainerConfig {
  Algorithm algorithm = Algorithm::maddpg;
  int32_t hidden = 64;
  int32_t layers = 2;
  double actor_lr = 1e-2;
  double critic_lr = 1e-2;
  double gamma = 0.95;
  double tau = 0.01;
  int32_t batch_size = 1024;
  int32_t update_every = 100;
  int64_t learning_starts = 25600;
  int64_t replay_capacity = 1000000;
  double grad_clip = 0.5;
  double actor_reg = 1e-3;
  double noise_start = 0.3;
  double noise_end = 0.05;
  int64_t noise_decay_episodes = 20000;
  CriticInput critic_input = CriticInput::state;
  bool share_pursuers = false;
  bool twin_critics = false;
  double target_noise = 0.0;
  double target_noise_clip = 0.5;
  int32_t policy_delay = 1;
  int32_t n_worlds = 1;
  int32_t n_threads = 1;
  uint64_t seed = 0;

  // Exploration noise of episode e: linear from noise_start to noise_end.
  double noise_std(int64_t episode) const;
};

// Throws dener::core::Error(invalid_argument) naming the first offending field.
void validate(const TrainerConfig& cfg);

}  // namespace dener::core::learn
