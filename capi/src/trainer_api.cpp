// The C ABI of the learner: dener::core::learn::Trainer, checkpoints and Policy.
#include <algorithm>
#include <cmath>
#include <memory>

#include "convert.hpp"
#include "dener/core/learn/checkpoint.hpp"
#include "dener/core/learn/policy.hpp"
#include "dener/core/learn/trainer.hpp"
#include "guard.hpp"
#include "handles.hpp"

using dener::capi::guard;
using dener::capi::require_capacity;
using dener::capi::require_not_null;
namespace learn = dener::core::learn;

struct dener_trainer {
  std::unique_ptr<learn::Trainer> t;
};

namespace {

constexpr size_t kTrainerConfigV1Size = sizeof(dener_trainer_config);
constexpr size_t kEpisodeMetricsV1Size = sizeof(dener_episode_metrics);

dener_trainer_config to_c(const learn::TrainerConfig& c) {
  dener_trainer_config o{};
  o.struct_size = sizeof(o);
  o.hidden = c.hidden;
  o.layers = c.layers;
  o.actor_lr = c.actor_lr;
  o.critic_lr = c.critic_lr;
  o.gamma = c.gamma;
  o.tau = c.tau;
  o.batch_size = c.batch_size;
  o.update_every = c.update_every;
  o.learning_starts = c.learning_starts;
  o.replay_capacity = c.replay_capacity;
  o.grad_clip = c.grad_clip;
  o.actor_reg = c.actor_reg;
  o.noise_start = c.noise_start;
  o.noise_end = c.noise_end;
  o.noise_decay_episodes = c.noise_decay_episodes;
  o.critic_input = static_cast<int32_t>(c.critic_input);
  o.share_pursuers = c.share_pursuers ? 1 : 0;
  o.twin_critics = c.twin_critics ? 1 : 0;
  o.target_noise = c.target_noise;
  o.target_noise_clip = c.target_noise_clip;
  o.policy_delay = c.policy_delay;
  o.n_worlds = c.n_worlds;
  o.n_threads = c.n_threads;
  o.seed = c.seed;
  return o;
}

learn::TrainerConfig from_c(const dener_trainer_config* user) {
  const dener_trainer_config o =
      dener::capi::read_sized(user, kTrainerConfigV1Size, to_c(learn::TrainerConfig{}), "trainer config");
  learn::TrainerConfig c;
  c.hidden = o.hidden;
  c.layers = o.layers;
  c.actor_lr = o.actor_lr;
  c.critic_lr = o.critic_lr;
  c.gamma = o.gamma;
  c.tau = o.tau;
  c.batch_size = o.batch_size;
  c.update_every = o.update_every;
  c.learning_starts = o.learning_starts;
  c.replay_capacity = o.replay_capacity;
  c.grad_clip = o.grad_clip;
  c.actor_reg = o.actor_reg;
  c.noise_start = o.noise_start;
  c.noise_end = o.noise_end;
  c.noise_decay_episodes = o.noise_decay_episodes;
  c.critic_input = static_cast<learn::CriticInput>(o.critic_input);
  c.share_pursuers = o.share_pursuers != 0;
  c.twin_critics = o.twin_critics != 0;
  c.target_noise = o.target_noise;
  c.target_noise_clip = o.target_noise_clip;
  c.policy_delay = o.policy_delay;
  c.n_worlds = o.n_worlds;
  c.n_threads = o.n_threads;
  c.seed = o.seed;
  learn::validate(c);
  return c;
}

dener_episode_metrics to_c(const learn::EpisodeMetrics& m) {
  dener_episode_metrics o{};
  o.struct_size = sizeof(o);
  o.episode = m.episode;
  o.env_steps = m.env_steps;
  o.update_rounds = m.update_rounds;
  o.pursuer_reward = m.pursuer_reward;
  o.evader_reward = m.evader_reward;
  std::copy(m.pursuer_terms.begin(), m.pursuer_terms.end(), o.pursuer_terms);
  std::copy(m.evader_terms.begin(), m.evader_terms.end(), o.evader_terms);
  o.dist_min = m.dist_min;
  o.dist_mean = m.dist_mean;
  o.dist_max = m.dist_max;
  o.captures = m.captures;
  o.mean_degree = m.mean_degree;
  o.reach_share = m.reach_share;
  o.critic_loss = m.critic_loss;
  o.actor_loss = m.actor_loss;
  o.noise_std = m.noise_std;
  o.elapsed_seconds = m.elapsed_seconds;
  return o;
}

learn::Trainer& trainer_of(dener_trainer* t) {
  require_not_null(t, "trainer");
  return *t->t;
}
const learn::Trainer& trainer_of(const dener_trainer* t) {
  require_not_null(t, "trainer");
  return *t->t;
}
learn::Policy& policy_of(dener_policy* p) {
  require_not_null(p, "policy");
  return p->p;
}
const learn::Policy& policy_of(const dener_policy* p) {
  require_not_null(p, "policy");
  return p->p;
}

void require_path(const char* path) {
  require_not_null(path, "path");
  if (path[0] == '\0') dener::core::invalid("path is empty");
}

}  // namespace

static_assert(DENER_TERM_COUNT == dener::core::kRewardTerms, "reward term count differs between C ABI and core");

extern "C" {

DENER_API dener_status dener_trainer_config_default(dener_trainer_config* cfg, size_t struct_size) {
  return guard(__func__, [&] {
    require_not_null(cfg, "cfg");
    if (struct_size < kTrainerConfigV1Size || struct_size > sizeof(dener_trainer_config))
      dener::core::fail(dener::core::Errc::struct_size,
                        "struct_size = " + std::to_string(struct_size) + " is not a size this library knows (expected " +
                            std::to_string(sizeof(dener_trainer_config)) + ")");
    dener::capi::write_sized(cfg, to_c(learn::TrainerConfig{}), struct_size);
  });
}

DENER_API dener_status dener_trainer_config_validate(const dener_trainer_config* cfg) {
  return guard(__func__, [&] { (void)from_c(cfg); });
}

DENER_API dener_status dener_trainer_create(const dener_world_config* world_cfg, const dener_trainer_config* trainer_cfg,
                                            dener_trainer** out) {
  if (out) *out = nullptr;
  return guard(__func__, [&] {
    require_not_null(out, "out");
    const dener::core::WorldConfig wc = dener::capi::from_c(world_cfg);
    const learn::TrainerConfig tc = from_c(trainer_cfg);
    *out = new dener_trainer{std::make_unique<learn::Trainer>(wc, tc)};
  });
}

DENER_API void dener_trainer_destroy(dener_trainer* trainer) { delete trainer; }

DENER_API dener_status dener_trainer_train(dener_trainer* trainer, int64_t episodes, dener_episode_callback callback,
                                           void* user) {
  return guard(__func__, [&] {
    learn::Trainer& t = trainer_of(trainer);
    if (episodes <= 0) dener::core::invalid("episodes = " + std::to_string(episodes) + " must be > 0");
    learn::EpisodeCallback cb;
    if (callback) {
      cb = [&](const learn::EpisodeMetrics& m) {
        const dener_episode_metrics c = to_c(m);
        return callback(&c, user) != 0;
      };
    }
    t.train(episodes, cb);
  });
}

DENER_API dener_status dener_trainer_progress(const dener_trainer* trainer, int64_t* episodes, int64_t* env_steps,
                                              int64_t* update_rounds) {
  return guard(__func__, [&] {
    const learn::Trainer& t = trainer_of(trainer);
    if (episodes) *episodes = t.episodes();
    if (env_steps) *env_steps = t.env_steps();
    if (update_rounds) *update_rounds = t.update_rounds();
  });
}

DENER_API dener_status dener_trainer_act(dener_trainer* trainer, const double* obs, size_t n_obs, double* actions,
                                         size_t n_actions, int32_t explore) {
  return guard(__func__, [&] {
    learn::Trainer& t = trainer_of(trainer);
    const learn::AgentLayout& l = t.layout();
    require_not_null(obs, "obs");
    require_not_null(actions, "actions");
    require_capacity(n_obs, static_cast<size_t>(l.n_agents) * l.obs_stride, "obs");
    require_capacity(n_actions, static_cast<size_t>(l.n_agents) * 2, "actions");
    const size_t n = static_cast<size_t>(l.n_agents) * l.obs_stride;
    for (size_t i = 0; i < n; ++i)
      if (!std::isfinite(obs[i])) dener::core::invalid("obs[" + std::to_string(i) + "] is not finite");
    t.act(obs, actions, explore != 0);
  });
}

DENER_API dener_status dener_trainer_get_config(const dener_trainer* trainer, dener_world_config* world_cfg,
                                                dener_trainer_config* trainer_cfg) {
  return guard(__func__, [&] {
    const learn::Trainer& t = trainer_of(trainer);
    if (!world_cfg && !trainer_cfg) dener::core::fail(dener::core::Errc::null_pointer, "world_cfg and trainer_cfg are both NULL");
    size_t ws = 0, ts = 0;
    if (world_cfg) ws = dener::capi::output_size(world_cfg, dener::capi::kWorldConfigV1Size, "world_cfg");
    if (trainer_cfg) ts = dener::capi::output_size(trainer_cfg, kTrainerConfigV1Size, "trainer_cfg");
    if (world_cfg) dener::capi::write_sized(world_cfg, dener::capi::to_c(t.world_config()), ws);
    if (trainer_cfg) dener::capi::write_sized(trainer_cfg, to_c(t.config()), ts);
  });
}

DENER_API dener_status dener_trainer_save(const dener_trainer* trainer, const char* path, int32_t include_replay) {
  return guard(__func__, [&] {
    const learn::Trainer& t = trainer_of(trainer);
    require_path(path);
    learn::save_checkpoint(t, path, include_replay != 0);
  });
}

DENER_API dener_status dener_trainer_load(const char* path, dener_trainer** out) {
  if (out) *out = nullptr;
  return guard(__func__, [&] {
    require_not_null(out, "out");
    require_path(path);
    *out = new dener_trainer{learn::load_checkpoint(path)};
  });
}

DENER_API dener_status dener_trainer_export_policy(const dener_trainer* trainer, const char* path) {
  return guard(__func__, [&] {
    const learn::Trainer& t = trainer_of(trainer);
    require_path(path);
    learn::export_policy(t, path);
  });
}

DENER_API dener_status dener_policy_load(const char* path, dener_policy** out) {
  if (out) *out = nullptr;
  return guard(__func__, [&] {
    require_not_null(out, "out");
    require_path(path);
    *out = new dener_policy{learn::Policy::load(path)};
  });
}

DENER_API void dener_policy_destroy(dener_policy* policy) { delete policy; }

DENER_API dener_status dener_policy_world_config(const dener_policy* policy, dener_world_config* cfg) {
  return guard(__func__, [&] {
    const learn::Policy& p = policy_of(policy);
    const size_t size = dener::capi::output_size(cfg, dener::capi::kWorldConfigV1Size, "cfg");
    dener::capi::write_sized(cfg, dener::capi::to_c(p.world_config()), size);
  });
}

DENER_API dener_status dener_policy_act(dener_policy* policy, int32_t agent, const double* obs, size_t n_obs,
                                        double* action, size_t n_action) {
  // No allocation on the success path: messages are built only on errors.
  return guard(__func__, [&] {
    learn::Policy& p = policy_of(policy);
    if (agent < 0 || agent >= p.n_agents())
      dener::core::invalid("agent = " + std::to_string(agent) + " is outside [0, " + std::to_string(p.n_agents()) + ")");
    require_not_null(obs, "obs");
    require_not_null(action, "action");
    const int32_t dim = p.obs_dim(agent);
    require_capacity(n_obs, static_cast<size_t>(dim), "obs");
    require_capacity(n_action, 2, "action");
    for (int32_t i = 0; i < dim; ++i)
      if (!std::isfinite(obs[i])) dener::core::invalid("obs[" + std::to_string(i) + "] is not finite");
    p.act(agent, obs, action);
  });
}

}  // extern "C"
