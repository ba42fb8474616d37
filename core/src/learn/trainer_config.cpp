#include "dener/core/learn/trainer_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "dener/core/error.hpp"

namespace dener::core::learn {
namespace {

void require(bool ok, const char* field, const std::string& value, const char* rule) {
  if (!ok) invalid(std::string("trainer config: ") + field + " = " + value + " " + rule);
}
std::string str(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
void range_i(const char* f, int64_t v, int64_t lo, int64_t hi) {
  require(v >= lo && v <= hi, f, std::to_string(v), ("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]").c_str());
}
void finite_ge(const char* f, double v, double lo) {
  require(std::isfinite(v) && v >= lo, f, str(v), ("must be finite and >= " + str(lo)).c_str());
}

}  // namespace

double TrainerConfig::noise_std(int64_t episode) const {
  if (noise_decay_episodes <= 0) return noise_end;
  const double f = std::min(1.0, static_cast<double>(episode) / static_cast<double>(noise_decay_episodes));
  return noise_start + (noise_end - noise_start) * f;
}

void validate(const TrainerConfig& c) {
  range_i("hidden", c.hidden, 1, 4096);
  range_i("layers", c.layers, 1, 4);
  finite_ge("actor_lr", c.actor_lr, 0.0);
  finite_ge("critic_lr", c.critic_lr, 0.0);
  require(std::isfinite(c.gamma) && c.gamma >= 0.0 && c.gamma <= 1.0, "gamma", str(c.gamma), "must be in [0, 1]");
  require(std::isfinite(c.tau) && c.tau > 0.0 && c.tau <= 1.0, "tau", str(c.tau), "must be in (0, 1]");
  range_i("batch_size", c.batch_size, 1, 1 << 20);
  range_i("update_every", c.update_every, 1, 1 << 30);
  range_i("learning_starts", c.learning_starts, 0, int64_t{1} << 40);
  range_i("replay_capacity", c.replay_capacity, 1, int64_t{1} << 34);
  require(c.replay_capacity >= c.batch_size, "replay_capacity", std::to_string(c.replay_capacity),
          "must be >= batch_size");
  require(c.learning_starts <= c.replay_capacity, "learning_starts", std::to_string(c.learning_starts),
          "must be <= replay_capacity (no update would ever run)");
  require(std::isfinite(c.grad_clip), "grad_clip", str(c.grad_clip), "must be finite (<= 0 disables clipping)");
  finite_ge("actor_reg", c.actor_reg, 0.0);
  finite_ge("noise_start", c.noise_start, 0.0);
  finite_ge("noise_end", c.noise_end, 0.0);
  range_i("noise_decay_episodes", c.noise_decay_episodes, 0, int64_t{1} << 40);
  range_i("critic_input", static_cast<int32_t>(c.critic_input), 0, 1);
  finite_ge("target_noise", c.target_noise, 0.0);
  finite_ge("target_noise_clip", c.target_noise_clip, 0.0);
  range_i("policy_delay", c.policy_delay, 1, 1000);
  range_i("n_worlds", c.n_worlds, 1, 65536);
  range_i("n_threads", c.n_threads, 0, 1024);
}

}  // namespace dener::core::learn
