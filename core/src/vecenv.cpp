#include "dener/core/vecenv.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "dener/core/error.hpp"

namespace dener::core {

namespace {
const VecEnvOptions& validated(const VecEnvOptions& opts) {
  validate(opts);
  return opts;
}
}  // namespace

void validate(const VecEnvOptions& c) {
  static constexpr const char* kWhat = "vecenv config";
  DENER_VECENV_FIELDS(DENER_FIELD_CHECK)
}

VecEnv::VecEnv(const WorldConfig& cfg, const VecEnvOptions& opts) : opts_(validated(opts)), pool_(opts.n_threads) {
  validate(cfg);
  worlds_.reserve(static_cast<size_t>(opts.n_worlds));
  for (int32_t b = 0; b < opts.n_worlds; ++b) {
    WorldConfig c = cfg;
    c.seed = derive_seed(cfg.seed, static_cast<uint64_t>(b));
    worlds_.emplace_back(c);
  }
}

void VecEnv::reset(uint64_t seed, double* obs) {
  const int32_t stride = obs_stride();
  const size_t per_world = static_cast<size_t>(n_agents()) * stride;
  pool_.parallel_for(n_worlds(), [this, seed, obs, per_world, stride](int64_t b) {
    World& w = worlds_[static_cast<size_t>(b)];
    w.reset_seeded(derive_seed(seed, static_cast<uint64_t>(b)));
    if (obs) w.observe(obs + per_world * b, stride);
  });
}

void VecEnv::step(const double* actions, const VecStepOutput& out) {
  const int32_t na = n_agents(), stride = obs_stride();
  const size_t n_actions = static_cast<size_t>(n_worlds()) * na * 2;
  const auto g = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return std::string(buf);
  };
  // Checked here for every world before any steps (World::step checks them too), so a bad
  // action leaves every world as it was; within the bound no world's step can fail.
  const bool valid = all_within(actions, n_actions, kMaxAction);
  for (size_t i = 0; !valid && i < n_actions; ++i) {  // which one, and why
    if (!(std::abs(actions[i]) <= kMaxAction))
      invalid("actions[" + std::to_string(i) + "] " +
              (std::isfinite(actions[i]) ? "= " + g(actions[i]) + " is outside [-" + g(kMaxAction) + ", " + g(kMaxAction) + "]"
                                         : std::string("is not finite")) +
              " (world " + std::to_string(i / (2 * na)) + ", agent " + std::to_string((i / 2) % na) + ")");
  }
  const size_t obs_per_world = static_cast<size_t>(na) * stride;
  // Everything by value, so that the pool's copy of the job holds it: a worker reading the
  // caller's stack per world shares cache lines with what the caller writes per world.
  const auto step_world = [this, actions, out, na, stride, obs_per_world](int64_t b) {
    World& w = worlds_[static_cast<size_t>(b)];
    w.step(actions + static_cast<size_t>(b) * na * 2);
    if (out.rewards) std::copy(w.rewards().begin(), w.rewards().end(), out.rewards + static_cast<size_t>(b) * na);
    if (out.terms)
      std::copy(w.terms().begin(), w.terms().end(), out.terms + static_cast<size_t>(b) * na * kRewardTerms);
    const bool done = w.steps() >= w.config().episode_length;
    if (out.done) out.done[b] = done ? 1 : 0;
    if (out.final_obs) w.observe(out.final_obs + obs_per_world * b, stride);
    if (done && opts_.auto_reset) w.reset();
    if (out.obs) w.observe(out.obs + obs_per_world * b, stride);
  };
  pool_.parallel_for(n_worlds(), step_world);
}

}  // namespace dener::core
