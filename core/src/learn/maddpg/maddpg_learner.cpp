#include "dener/core/learn/maddpg/maddpg_learner.hpp"

#include <algorithm>
#include <string>

#include "dener/core/error.hpp"

namespace dener::core::learn::maddpg {
namespace {

Maddpg make_maddpg(const AgentLayout& layout, const TrainerConfig& cfg) {
  Rng init(derive_seed(cfg.seed, 1));
  return Maddpg(layout, cfg, init);
}

ReplayShape replay_shape(const AgentLayout& l, const TrainerConfig& cfg) {
  return ReplayShape{l.n_agents * l.obs_stride, 2 * l.n_agents, l.n_agents,
                     cfg.critic_input == CriticInput::state ? l.state_len : 0};
}

std::vector<int32_t> layer_sizes(const MlpParams& p) {
  std::vector<int32_t> s{p.in_dim()};
  for (const Mat& w : p.w) s.push_back(static_cast<int32_t>(w.rows()));
  return s;
}

// An Adam step count from a file: t grows by one per update round, and a negative or huge one
// would make the bias correction (1 - beta^t) meaningless or overflow ++t.
int64_t read_adam_step(const TensorReader& r, const std::string& name) {
  const int64_t t = r.read<int64_t>(name, {})[0];
  if (t < 0 || t > (int64_t{1} << 53))
    fail(Errc::format, r.source() + ": tensor '" + name + "' = " + std::to_string(t) + " is outside [0, 2^53]");
  return t;
}

}  // namespace

MaddpgLearner::MaddpgLearner(const AgentLayout& layout, const TrainerConfig& cfg)
    : cfg_(cfg), maddpg_(make_maddpg(layout, cfg)), replay_(cfg.replay_capacity, replay_shape(layout, cfg)) {}

void MaddpgLearner::act(const double* obs, int32_t n_worlds, ActMode mode, int64_t episode, Rng& rng,
                        double* actions) {
  // Off-policy: a rollout step keeps nothing here; store() gets the actions taken.
  const double sigma = mode == ActMode::deterministic ? 0.0 : cfg_.noise_std(episode);
  maddpg_.act(obs, n_worlds, sigma, rng, actions);
}

void MaddpgLearner::store(const VecTransition& s) {
  const AgentLayout& l = maddpg_.layout();
  const size_t na = static_cast<size_t>(l.n_agents);
  const size_t obs_w = na * static_cast<size_t>(l.obs_stride);
  const size_t sl = static_cast<size_t>(replay_.shape().state_len);
  for (size_t b = 0; b < static_cast<size_t>(s.n_worlds); ++b)
    // Truncated episodes are not terminal: their done stays 0 and the critic bootstraps (as
    // openai/maddpg does for its time limit).
    replay_.add(s.obs + b * obs_w, s.actions + b * na * 2, s.rewards + b * na, s.next_obs + b * obs_w,
                sl ? s.state + b * sl : nullptr, sl ? s.next_state + b * sl : nullptr, s.terminated[b] != 0);
  since_update_ += s.n_worlds;
  // Rounds that fall due before learning_starts transitions are stored are skipped, not saved up.
  if (replay_.size() < std::max<int64_t>(cfg_.learning_starts, 1)) since_update_ %= cfg_.update_every;
}

void MaddpgLearner::update(Rng& rng, ThreadPool& pool) {
  since_update_ -= cfg_.update_every;
  replay_.sample(rng, cfg_.batch_size, batch_);
  maddpg_.update(replay_, batch_, rng, pool);
}

LearnerProgress MaddpgLearner::progress() const {
  return LearnerProgress{since_update_, maddpg_.rounds(), maddpg_.last_losses()};
}

void MaddpgLearner::restore_progress(const LearnerProgress& p) {
  // update() runs while since_update >= update_every: a larger value from a file would make the
  // next train() update that many times over (with 2^60, forever).
  if (p.since_update < 0 || p.since_update >= cfg_.update_every)
    fail(Errc::format, "tensor 'trainer.counters' since_update = " + std::to_string(p.since_update) +
                           " is outside [0, update_every = " + std::to_string(cfg_.update_every) + ")");
  since_update_ = p.since_update;
  maddpg_.set_rounds(p.rounds);
  maddpg_.set_last_losses(p.losses);
}

std::vector<TensorSpec> MaddpgLearner::tensors(const AgentLayout& layout, const TrainerConfig& cfg) {
  std::vector<TensorSpec> out;
  // As TensorWriter::add_mlp names and shapes an MLP's layers.
  const auto mlp = [&](const std::string& prefix, const std::vector<int32_t>& sizes) {
    for (size_t l = 0; l + 1 < sizes.size(); ++l) {
      out.push_back({prefix + ".w" + std::to_string(l), Dtype::F32, {sizes[l + 1], sizes[l]}});
      out.push_back({prefix + ".b" + std::to_string(l), Dtype::F32, {sizes[l + 1]}});
    }
  };
  const std::vector<UnitShape> units = unit_shapes(layout, cfg);
  for (size_t u = 0; u < units.size(); ++u) {
    const std::string n = std::to_string(u);
    mlp("actor." + n, units[u].actor);
    mlp("actor_target." + n, units[u].actor);
    mlp("adam.actor." + n + ".m", units[u].actor);
    mlp("adam.actor." + n + ".v", units[u].actor);
    out.push_back({"adam.actor." + n + ".t", Dtype::I64, {}});
    for (int32_t c = 0; c < units[u].n_critics; ++c) {
      const std::string nc = n + "." + std::to_string(c);
      mlp("critic." + nc, units[u].critic);
      mlp("critic_target." + nc, units[u].critic);
      mlp("adam.critic." + nc + ".m", units[u].critic);
      mlp("adam.critic." + nc + ".v", units[u].critic);
      out.push_back({"adam.critic." + nc + ".t", Dtype::I64, {}});
    }
  }
  return out;
}

void MaddpgLearner::save(TensorWriter& w, bool include_storage) const {
  for (size_t u = 0; u < maddpg_.units().size(); ++u) {
    const Unit& unit = maddpg_.units()[u];
    const std::string n = std::to_string(u);
    w.add_mlp("actor." + n, unit.actor);
    w.add_mlp("actor_target." + n, unit.actor_target);
    w.add_mlp("adam.actor." + n + ".m", unit.actor_opt[0].m);
    w.add_mlp("adam.actor." + n + ".v", unit.actor_opt[0].v);
    w.add<int64_t>("adam.actor." + n + ".t", {}, {unit.actor_opt[0].t});
    for (size_t c = 0; c < unit.critic.size(); ++c) {
      const std::string nc = n + "." + std::to_string(c);
      w.add_mlp("critic." + nc, unit.critic[c]);
      w.add_mlp("critic_target." + nc, unit.critic_target[c]);
      w.add_mlp("adam.critic." + nc + ".m", unit.critic_opt[c].m);
      w.add_mlp("adam.critic." + nc + ".v", unit.critic_opt[c].v);
      w.add<int64_t>("adam.critic." + nc + ".t", {}, {unit.critic_opt[c].t});
    }
  }
  if (include_storage) save_replay(w);
}

void MaddpgLearner::load(const TensorReader& r) {
  for (size_t u = 0; u < maddpg_.units().size(); ++u) {
    Unit& unit = maddpg_.units()[u];
    const std::string n = std::to_string(u);
    r.read_mlp("actor." + n, unit.actor);
    r.read_mlp("actor_target." + n, unit.actor_target);
    r.read_mlp("adam.actor." + n + ".m", unit.actor_opt[0].m);
    r.read_mlp("adam.actor." + n + ".v", unit.actor_opt[0].v);
    unit.actor_opt[0].t = read_adam_step(r, "adam.actor." + n + ".t");
    for (size_t c = 0; c < unit.critic.size(); ++c) {
      const std::string nc = n + "." + std::to_string(c);
      r.read_mlp("critic." + nc, unit.critic[c]);
      r.read_mlp("critic_target." + nc, unit.critic_target[c]);
      r.read_mlp("adam.critic." + nc + ".m", unit.critic_opt[c].m);
      r.read_mlp("adam.critic." + nc + ".v", unit.critic_opt[c].v);
      unit.critic_opt[c].t = read_adam_step(r, "adam.critic." + nc + ".t");
    }
  }
  if (r.has("replay.cursor")) load_replay(r);
}

void MaddpgLearner::save_replay(TensorWriter& w) const {
  const ReplayShape& s = replay_.shape();
  const int64_t n = replay_.size();
  const auto rows = [&](const char* name, const float* data, int32_t len) {
    w.add_view<float>(name, {n, len}, std::span<const float>(data, static_cast<size_t>(n * len)));
  };
  w.add<int64_t>("replay.cursor", {2}, {replay_.size(), replay_.next()});
  rows("replay.obs", replay_.raw_obs(), s.obs_len);
  rows("replay.next_obs", replay_.raw_next_obs(), s.obs_len);
  rows("replay.act", replay_.raw_act(), s.act_len);
  rows("replay.rew", replay_.raw_rew(), s.rew_len);
  if (s.state_len > 0) {
    rows("replay.state", replay_.raw_state(), s.state_len);
    rows("replay.next_state", replay_.raw_next_state(), s.state_len);
  }
  w.add_view<float>("replay.done", {n}, std::span<const float>(replay_.raw_done(), static_cast<size_t>(n)));
}

void MaddpgLearner::load_replay(const TensorReader& r) {
  const ReplayShape& s = replay_.shape();
  const auto cursor = r.read<int64_t>("replay.cursor", {2});
  const int64_t n = cursor[0];
  if (n < 0 || n > replay_.capacity())
    fail(Errc::format, r.source() + ": replay holds " + std::to_string(n) + " rows, capacity is " +
                           std::to_string(replay_.capacity()));
  const auto rows = [&](const char* name, float* dst, int32_t len) {
    if (len == 0) return;
    r.read_into<float>(name, {n, len}, std::span<float>(dst, static_cast<size_t>(n * len)));
  };
  rows("replay.obs", replay_.raw_obs(), s.obs_len);
  rows("replay.next_obs", replay_.raw_next_obs(), s.obs_len);
  rows("replay.act", replay_.raw_act(), s.act_len);
  rows("replay.rew", replay_.raw_rew(), s.rew_len);
  rows("replay.state", replay_.raw_state(), s.state_len);
  rows("replay.next_state", replay_.raw_next_state(), s.state_len);
  r.read_into<float>("replay.done", {n}, std::span<float>(replay_.raw_done(), static_cast<size_t>(n)));
  replay_.restore_cursor(n, cursor[1]);
}

void MaddpgLearner::save_actors(TensorWriter& w) const {
  for (size_t u = 0; u < maddpg_.units().size(); ++u) w.add_mlp("actor." + std::to_string(u), maddpg_.units()[u].actor);
}

std::vector<ActorUnit> MaddpgLearner::actor_units() const {
  std::vector<ActorUnit> out;
  for (const Unit& u : maddpg_.units()) out.push_back(ActorUnit{u.agents, u.obs_dim, layer_sizes(u.actor)});
  return out;
}

}  // namespace dener::core::learn::maddpg
