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
#include "records.hpp"

using dener::capi::guard;
using dener::capi::require_capacity;
using dener::capi::require_not_null;
namespace learn = dener::core::learn;

namespace {

learn::Trainer& trainer_of(dener_trainer* t) {
  require_not_null(t, "trainer");
  return *t->ptr;
}
const learn::Trainer& trainer_of(const dener_trainer* t) {
  require_not_null(t, "trainer");
  return *t->ptr;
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
    dener::capi::write_default(cfg, struct_size, dener::capi::kTrainerConfigSizes,
                               dener::capi::to_c(learn::TrainerConfig{}));
  });
}

DENER_API dener_status dener_trainer_config_validate(const dener_trainer_config* cfg) {
  return guard(__func__, [&] { (void)dener::capi::from_c(cfg); });
}

DENER_API dener_status dener_trainer_create(const dener_world_config* world_cfg, const dener_trainer_config* trainer_cfg,
                                            dener_trainer** out) {
  if (out) *out = nullptr;
  return guard(__func__, [&] {
    require_not_null(out, "out");
    const dener::core::WorldConfig wc = dener::capi::from_c(world_cfg);
    const learn::TrainerConfig tc = dener::capi::from_c(trainer_cfg);
    *out = new dener_trainer(std::make_unique<learn::Trainer>(wc, tc));
  });
}

DENER_API void dener_trainer_destroy(dener_trainer* trainer) {
  if (trainer && !trainer->is_borrowed) delete trainer;
}

DENER_API dener_status dener_trainer_train(dener_trainer* trainer, int64_t episodes, dener_episode_callback callback,
                                           void* user) {
  return guard(__func__, [&] {
    learn::Trainer& t = trainer_of(trainer);
    if (trainer->is_borrowed)
      dener::core::fail(dener::core::Errc::state,
                        "trainer belongs to a run: train it with dener_run_train (which keeps metrics.csv and the "
                        "checkpoints in step)");
    if (episodes <= 0) dener::core::invalid("episodes = " + std::to_string(episodes) + " must be > 0");
    learn::EpisodeCallback cb;
    if (callback) {
      cb = [&](const learn::EpisodeMetrics& m) {
        const dener_episode_metrics c = dener::capi::to_c(m);
        return callback(&c, user) != 0;
      };
    }
    t.train(episodes, cb);
  });
}

DENER_API dener_status dener_trainer_stop_callback_set(dener_trainer* trainer, dener_stop_callback callback, void* user) {
  return guard(__func__, [&] {
    learn::Trainer& t = trainer_of(trainer);
    if (callback)
      t.set_stop_poll([callback, user] { return callback(user) != 0; });
    else
      t.set_stop_poll({});
  });
}

DENER_API dener_status dener_trainer_progress_get(const dener_trainer* trainer, int64_t* episodes, int64_t* env_steps,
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
    t.act(obs, actions, explore != 0);  // DENER_ERR_STATE, actions unwritten, for a NaN action
  });
}

DENER_API dener_status dener_trainer_config_get(const dener_trainer* trainer, dener_world_config* world_cfg,
                                                dener_trainer_config* trainer_cfg) {
  return guard(__func__, [&] {
    const learn::Trainer& t = trainer_of(trainer);
    if (!world_cfg && !trainer_cfg) dener::core::fail(dener::core::Errc::null_pointer, "world_cfg and trainer_cfg are both NULL");
    size_t ws = 0, ts = 0;
    if (world_cfg) ws = dener::capi::output_size(world_cfg, dener::capi::kWorldConfigV1Size, "world_cfg");
    if (trainer_cfg) ts = dener::capi::output_size(trainer_cfg, dener::capi::kTrainerConfigSizes, "trainer_cfg");
    if (world_cfg) dener::capi::write_sized(world_cfg, dener::capi::to_c(t.world_config()), ws);
    if (trainer_cfg) dener::capi::write_sized(trainer_cfg, dener::capi::to_c(t.config()), ts);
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
    *out = new dener_trainer(learn::load_checkpoint(path));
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

DENER_API dener_status dener_policy_world_config_get(const dener_policy* policy, dener_world_config* cfg) {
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
    // Finite weights can still overflow float32 (FLT_MAX * FLT_MAX = Inf, then Inf - Inf =
    // NaN): such an action must not reach a caller as DENER_OK (issue 12). Written only if finite.
    double u[2];
    p.act(agent, obs, u);
    if (!std::isfinite(u[0]) || !std::isfinite(u[1]))
      dener::core::fail(dener::core::Errc::state, "the actor of agent " + std::to_string(agent) +
                                                      " gave a non-finite action for this observation (its weights "
                                                      "overflow float32): the policy is unusable");
    action[0] = u[0];
    action[1] = u[1];
  });
}

}  // extern "C"
