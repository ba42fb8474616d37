#include "dener/core/learn/trainer_config.hpp"

#include <algorithm>
#include <string>

#include "dener/core/error.hpp"

namespace dener::core::learn {

double TrainerConfig::noise_std(int64_t episode) const {
  if (noise_decay_episodes <= 0) return noise_end;
  const double f = std::min(1.0, static_cast<double>(episode) / static_cast<double>(noise_decay_episodes));
  return noise_start + (noise_end - noise_start) * f;
}

void validate(const TrainerConfig& c) {
  static constexpr const char* kWhat = "trainer config";
  DENER_TRAINER_FIELDS(DENER_FIELD_CHECK)
  // Rules between fields.
  if (c.replay_capacity < c.batch_size)
    invalid("trainer config: replay_capacity = " + std::to_string(c.replay_capacity) + " must be >= batch_size");
  if (c.learning_starts > c.replay_capacity)
    invalid("trainer config: learning_starts = " + std::to_string(c.learning_starts) +
            " must be <= replay_capacity (no update would ever run)");
  if (c.algorithm == Algorithm::mappo) {
    // A rollout's transitions must fill every minibatch, and every update round (one epoch)
    // follows at least one stored transition (checkpoints check update_rounds <= env_steps).
    const int64_t per_rollout = int64_t{c.ppo_rollout_length} * c.n_worlds;
    if (c.ppo_minibatches > per_rollout)
      invalid("trainer config: ppo_minibatches = " + std::to_string(c.ppo_minibatches) +
              " must be <= ppo_rollout_length x n_worlds = " + std::to_string(per_rollout));
    if (c.ppo_epochs > per_rollout)
      invalid("trainer config: ppo_epochs = " + std::to_string(c.ppo_epochs) +
              " must be <= ppo_rollout_length x n_worlds = " + std::to_string(per_rollout));
  }
}

}  // namespace dener::core::learn
