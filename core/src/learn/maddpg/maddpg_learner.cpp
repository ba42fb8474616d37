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
  ReplayShape s;
  s.obs_len = l.n_agents * l.obs_stride;
  s.act_len = 2 * l.n_agents;
  s.rew_len = l.n_agents;
  s.state_len = cfg.critic_input == CriticInput::state ? l.state_len : 0;
  s.n_worlds = cfg.n_worlds;
  s.episode_hint = std::max(l.episode_length, 1);
  return s;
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
  ended_.resize(static_cast<size_t>(s.n_worlds));
  for (size_t b = 0; b < ended_.size(); ++b) ended_[b] = (s.terminated[b] || s.truncated[b]) ? 1 : 0;
  // Truncated episodes are not terminal: their done stays 0 and the critic bootstraps (as
  // openai/maddpg does for its time limit); either way the world is reset (ended).
  const bool st = replay_.shape().state_len > 0;
  replay_.add_step(s.obs, s.actions, s.rewards, s.next_obs, st ? s.state : nullptr, st ? s.next_state : nullptr,
                   s.terminated, ended_.data());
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
  const auto mlp = [&out](const std::string& prefix, const std::vector<int32_t>& sizes) {
    add_mlp_specs(out, prefix, sizes);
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
  else if (r.has("replay.log_rows")) load_storage_tail(r);
}

void MaddpgLearner::save_replay(TensorWriter& w) const {
  const ReplayShape& s = replay_.shape();
  const int64_t n = replay_.size();
  ReplayBuffer::Columns c = replay_.columns();
  w.add<int64_t>("replay.cursor", {2}, {n, n == 0 ? 0 : replay_.rows_added() % replay_.capacity()});
  w.add<float>("replay.obs", {n, s.obs_len}, std::move(c.obs));
  w.add<float>("replay.next_obs", {n, s.obs_len}, std::move(c.next_obs));
  w.add<float>("replay.act", {n, s.act_len}, std::move(c.act));
  w.add<float>("replay.rew", {n, s.rew_len}, std::move(c.rew));
  if (s.state_len > 0) {
    w.add<float>("replay.state", {n, s.state_len}, std::move(c.state));
    w.add<float>("replay.next_state", {n, s.state_len}, std::move(c.next_state));
  }
  w.add<float>("replay.done", {n}, std::move(c.done));
}

void MaddpgLearner::load_replay(const TensorReader& r) {
  const ReplayShape& s = replay_.shape();
  const auto cursor = r.read<int64_t>("replay.cursor", {2});
  const int64_t n = cursor[0];
  if (n < 0 || n > replay_.capacity())
    fail(Errc::format, r.source() + ": replay holds " + std::to_string(n) + " rows, capacity is " +
                           std::to_string(replay_.capacity()));
  ReplayBuffer::Columns c;
  const auto rows = [&](const char* name, std::vector<float>& dst, int32_t len) {
    if (len == 0) return;
    dst = r.read<float>(name, {n, len});
  };
  rows("replay.obs", c.obs, s.obs_len);
  rows("replay.next_obs", c.next_obs, s.obs_len);
  rows("replay.act", c.act, s.act_len);
  rows("replay.rew", c.rew, s.rew_len);
  rows("replay.state", c.state, s.state_len);
  rows("replay.next_state", c.next_state, s.state_len);
  c.done = r.read<float>("replay.done", {n});
  try {
    replay_.restore_columns(c, n, cursor[1]);
  } catch (const Error& e) {
    fail(Errc::format, r.source() + ": " + e.what());
  }
}

// With a log: the rows are in its records; the file holds the row count and the successors of
// the newest rows (pending), so that load can check the records against it.
void MaddpgLearner::save_storage_tail(TensorWriter& w) const {
  const ReplayShape& s = replay_.shape();
  w.add<int64_t>("replay.log_rows", {2}, {replay_.oldest_row(), replay_.rows_added()});
  w.add<float>("replay.pending_obs", {s.n_worlds, s.obs_len}, replay_.pending_obs());
  if (s.state_len > 0) w.add<float>("replay.pending_state", {s.n_worlds, s.state_len}, replay_.pending_state());
}

void MaddpgLearner::load_storage_tail(const TensorReader& r) {
  const ReplayShape& s = replay_.shape();
  const auto rows = r.read<int64_t>("replay.log_rows", {2});
  if (rows[0] != replay_.oldest_row() || rows[1] != replay_.rows_added())
    fail(Errc::format, r.source() + ": its replay log holds rows [" + std::to_string(replay_.oldest_row()) + ", " +
                           std::to_string(replay_.rows_added()) + "), the checkpoint counts [" + std::to_string(rows[0]) +
                           ", " + std::to_string(rows[1]) + ")");
  const auto obs = r.read<float>("replay.pending_obs", {s.n_worlds, s.obs_len});
  const auto state = s.state_len > 0 ? r.read<float>("replay.pending_state", {s.n_worlds, s.state_len}) : std::vector<float>{};
  replay_.restore_pending(obs, state);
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
