// The learner's configuration. DENER_TRAINER_FIELDS is the one description of every field (see
// field.hpp for its columns); defaults are openai/maddpg's, and for the ppo_* rows
// (MAPPO's) the MAPPO paper's MPE settings. The fields' meaning is documented at
// dener_trainer_config in dener.h.
#pragma once

#include <cstdint>

#include "dener/core/field.hpp"

namespace dener::core::learn {

enum class CriticInput : int32_t { state = 0, obs = 1 };
enum class Algorithm : int32_t { maddpg = 0, mappo = 1 };

inline constexpr const char* kCriticInputNames[] = {"state", "obs"};
inline constexpr const char* kAlgorithmNames[] = {"maddpg", "mappo"};

// clang-format off
#define DENER_TRAINER_FIELDS(X) \
  X(int32_t, hidden, 64, 1, 4096, closed, kNoNames, "units per hidden layer") \
  X(int32_t, layers, 2, 1, 4, closed, kNoNames, "hidden layers") \
  X(double, actor_lr, 1e-2, 0, kInf, closed, kNoNames, "Adam learning rate of the actors") \
  X(double, critic_lr, 1e-2, 0, kInf, closed, kNoNames, "Adam learning rate of the critics") \
  X(double, gamma, 0.95, 0, 1, closed, kNoNames, "discount") \
  X(double, tau, 0.01, 0, 1, above, kNoNames, "Polyak rate of the target networks") \
  X(int32_t, batch_size, 1024, 1, 1 << 20, closed, kNoNames, "transitions per update") \
  X(int32_t, update_every, 100, 1, 1 << 30, closed, kNoNames, "env steps per update round") \
  X(int64_t, learning_starts, 25600, 0, double(int64_t{1} << 40), closed, kNoNames, "transitions stored before the first update") \
  X(int64_t, replay_capacity, 1000000, 1, double(int64_t{1} << 34), closed, kNoNames, "transitions kept (ring)") \
  X(double, grad_clip, 0.5, 0, 0, any, kNoNames, "per-tensor gradient-norm clip (<= 0 disables)") \
  X(double, actor_reg, 1e-3, 0, kInf, closed, kNoNames, "weight of mean(pre-tanh^2) in the actor loss") \
  X(double, noise_start, 0.3, 0, kInf, closed, kNoNames, "exploration noise std at episode 0") \
  X(double, noise_end, 0.05, 0, kInf, closed, kNoNames, "exploration noise std from noise_decay_episodes on") \
  X(int64_t, noise_decay_episodes, 20000, 0, double(int64_t{1} << 40), closed, kNoNames, "episodes of the linear noise decay") \
  X(CriticInput, critic_input, CriticInput::state, 0, 0, closed, kCriticInputNames, "state: global state; obs: concatenated observations") \
  X(bool, share_pursuers, false, 0, 0, any, kNoNames, "one actor and one critic for all pursuers") \
  X(bool, twin_critics, false, 0, 0, any, kNoNames, "TD3's clipped double-Q") \
  X(double, target_noise, 0.0, 0, kInf, closed, kNoNames, "TD3 target smoothing std (0 = off)") \
  X(double, target_noise_clip, 0.5, 0, kInf, closed, kNoNames, "the smoothing noise is clipped to +-this") \
  X(int32_t, policy_delay, 1, 1, 1000, closed, kNoNames, "actors and targets update every this many rounds") \
  X(int32_t, n_worlds, 1, 1, 65536, closed, kNoNames, "parallel worlds feeding the learner") \
  X(int32_t, n_threads, 0, 0, 1024, closed, kNoNames, "threads stepping the worlds and updating the agents (0 = one per core)") \
  X(uint64_t, seed, 0, 0, 0, any, kNoNames, "network initialisation, noise and sampling") \
  X(Algorithm, algorithm, Algorithm::maddpg, 0, 0, closed, kAlgorithmNames, "the learner") \
  X(double, ppo_actor_lr, 7e-4, 0, kInf, closed, kNoNames, "MAPPO: Adam learning rate of the actors (and log-stds)") \
  X(double, ppo_critic_lr, 7e-4, 0, kInf, closed, kNoNames, "MAPPO: Adam learning rate of the value networks") \
  X(double, ppo_gamma, 0.99, 0, 1, closed, kNoNames, "MAPPO: discount") \
  X(double, ppo_gae_lambda, 0.95, 0, 1, closed, kNoNames, "MAPPO: GAE lambda") \
  X(double, ppo_clip, 0.2, 0, 1, above, kNoNames, "MAPPO: clip range of the probability ratio (and of the value change)") \
  X(double, ppo_entropy_coef, 0.01, 0, kInf, closed, kNoNames, "MAPPO: weight of the entropy bonus") \
  X(double, ppo_value_coef, 1.0, 0, kInf, closed, kNoNames, "MAPPO: weight of the value loss") \
  X(double, ppo_huber_delta, 10.0, 0, kInf, above, kNoNames, "MAPPO: Huber loss threshold of the value loss") \
  X(double, ppo_max_grad_norm, 10.0, 0, 0, any, kNoNames, "MAPPO: global gradient-norm clip per network (<= 0 disables)") \
  X(double, ppo_log_std_init, 0.0, -20, 2, closed, kNoNames, "MAPPO: initial log-std of the pre-tanh Gaussian") \
  X(int32_t, ppo_rollout_length, 800, 1, 1 << 20, closed, kNoNames, "MAPPO: vector steps per rollout (x n_worlds transitions per agent per update)") \
  X(int32_t, ppo_epochs, 10, 1, 1000, closed, kNoNames, "MAPPO: passes over each rollout") \
  X(int32_t, ppo_minibatches, 1, 1, 1 << 20, closed, kNoNames, "MAPPO: minibatches per epoch") \
  X(bool, ppo_clip_value, true, 0, 0, any, kNoNames, "MAPPO: clipped value loss") \
  X(bool, ppo_value_norm, true, 0, 0, any, kNoNames, "MAPPO: value targets normalised by running mean/std") \
  X(bool, ppo_share, true, 0, 0, any, kNoNames, "MAPPO: one actor and one value network per team")
// clang-format on

struct TrainerConfig {
  DENER_TRAINER_FIELDS(DENER_FIELD_MEMBER)

  // Exploration noise of episode e: linear from noise_start to noise_end.
  double noise_std(int64_t episode) const;
};

// Throws dener::core::Error(invalid_argument) naming the first offending field.
void validate(const TrainerConfig& cfg);

}  // namespace dener::core::learn
