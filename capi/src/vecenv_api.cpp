// The C ABI of dener::core::VecEnv.
#include <memory>

#include "convert.hpp"
#include "guard.hpp"
#include "handles.hpp"

using dener::capi::guard;
using dener::capi::require_capacity;
using dener::capi::require_not_null;

namespace {

dener::core::VecEnv& env_of(dener_vecenv* e) {
  require_not_null(e, "env");
  return *e->env;
}
const dener::core::VecEnv& env_of(const dener_vecenv* e) {
  require_not_null(e, "env");
  return *e->env;
}


}  // namespace

extern "C" {

DENER_API dener_status dener_vecenv_config_default(dener_vecenv_config* cfg, size_t struct_size) {
  return guard(__func__, [&] {
    dener::capi::write_default(cfg, struct_size, dener::capi::kVecenvConfigV1Size,
                               dener::capi::to_c(dener::core::VecEnvOptions{}));
  });
}

DENER_API dener_status dener_vecenv_create(const dener_world_config* world_cfg, const dener_vecenv_config* vec_cfg,
                                           dener_vecenv** out) {
  if (out) *out = nullptr;
  return guard(__func__, [&] {
    require_not_null(out, "out");
    const dener::core::WorldConfig wc = dener::capi::from_c(world_cfg);
    const dener::core::VecEnvOptions opts = dener::capi::from_c(vec_cfg);
    *out = new dener_vecenv(std::make_unique<dener::core::VecEnv>(wc, opts));
  });
}

DENER_API void dener_vecenv_destroy(dener_vecenv* env) { delete env; }

DENER_API dener_status dener_vecenv_info_get(const dener_vecenv* env, dener_world_info* info, int32_t* n_worlds) {
  return guard(__func__, [&] {
    const dener::core::VecEnv& e = env_of(env);
    require_not_null(info, "info");
    require_not_null(n_worlds, "n_worlds");
    dener::capi::world_info(e.world(0), info);
    *n_worlds = e.n_worlds();
  });
}

DENER_API dener_status dener_vecenv_reset(dener_vecenv* env, uint64_t seed, double* obs, size_t n_obs) {
  return guard(__func__, [&] {
    dener::core::VecEnv& e = env_of(env);
    if (obs) require_capacity(n_obs, static_cast<size_t>(e.n_worlds()) * e.n_agents() * e.obs_stride(), "obs");
    e.reset(seed, obs);
  });
}

DENER_API dener_status dener_vecenv_step(dener_vecenv* env, const double* actions, size_t n_actions, double* obs,
                                         size_t n_obs, double* rewards, size_t n_rewards, double* terms,
                                         size_t n_terms, uint8_t* done, size_t n_done, double* final_obs,
                                         size_t n_final_obs) {
  return guard(__func__, [&] {
    dener::core::VecEnv& e = env_of(env);
    const size_t b = static_cast<size_t>(e.n_worlds()), a = static_cast<size_t>(e.n_agents());
    const size_t obs_len = b * a * static_cast<size_t>(e.obs_stride());
    require_not_null(actions, "actions");
    require_capacity(n_actions, b * a * 2, "actions");
    if (obs) require_capacity(n_obs, obs_len, "obs");
    if (rewards) require_capacity(n_rewards, b * a, "rewards");
    if (terms) require_capacity(n_terms, b * a * DENER_TERM_COUNT, "terms");
    if (done) require_capacity(n_done, b, "done");
    if (final_obs) require_capacity(n_final_obs, obs_len, "final_obs");
    e.step(actions, dener::core::VecStepOutput{obs, rewards, terms, done, final_obs});
  });
}

DENER_API dener_status dener_vecenv_world_get(dener_vecenv* env, int32_t b, dener_world** world) {
  if (world) *world = nullptr;
  return guard(__func__, [&] {
    dener::core::VecEnv& e = env_of(env);
    require_not_null(world, "world");
    if (b < 0 || b >= e.n_worlds())
      dener::core::invalid("b = " + std::to_string(b) + " is outside [0, " + std::to_string(e.n_worlds()) + ")");
    *world = &env->views[static_cast<size_t>(b)];
  });
}

}  // extern "C"
