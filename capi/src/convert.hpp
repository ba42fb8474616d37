// Conversions between the C ABI's config structs and core's, field by field from the config
// tables (dener/core/field.hpp), and the reflection of those tables (dener_config_field_*).
// convert.cpp checks at compile time that each table and its struct in dener.h agree member by
// member: a member missing from a table, a different type or another order fails the build.
#pragma once

#include <cstddef>

#include "dener/core/config.hpp"
#include "dener/core/deploy.hpp"
#include "dener/core/learn/trainer_config.hpp"
#include "dener/core/run/run_config.hpp"
#include "dener/core/vecenv.hpp"
#include "dener/dener.h"
#include "guard.hpp"

namespace dener::capi {

// The sizes of the structs in ABI 1.0: the smallest struct_size accepted.
// dener_world_config ended at w_distance in 0.1 and 0.2 (0.3 appended integration).
inline constexpr size_t kWorldConfigV1Size = offsetof(dener_world_config, integration);
inline constexpr size_t kVecenvConfigV1Size = sizeof(dener_vecenv_config);
// dener_trainer_config grew twice: 0.1 ended before algorithm, 0.2 before the ppo_* fields.
inline constexpr boundary::EarlierSizes kTrainerConfigSizes{offsetof(dener_trainer_config, algorithm),
                                                            offsetof(dener_trainer_config, ppo_actor_lr)};
// dener_deploy_config ended at horizon_steps in 0.2 (0.3 appended max_pose_lead_s .. landed_z).
inline constexpr size_t kDeployConfigV1Size = offsetof(dener_deploy_config, max_pose_lead_s);
// Appended in 0.2: their first published sizes are today's, but dener_run_info's, which
// ended at checkpoint_seconds before the time_*_seconds fields were appended.
inline constexpr size_t kRunConfigV1Size = sizeof(dener_run_config);
inline constexpr size_t kRunInfoV1Size = offsetof(dener_run_info, time_act_seconds);
// dener_world_info ended at episode in 0.1 and 0.2 (0.3 appended rng_state).
inline constexpr size_t kWorldInfoV1Size = offsetof(dener_world_info, rng_state);
inline constexpr size_t kNetworkStatsV1Size = sizeof(dener_network_stats);

dener_world_config to_c(const WorldConfig& cfg);
dener_vecenv_config to_c(const VecEnvOptions& opts);
dener_trainer_config to_c(const learn::TrainerConfig& cfg);
dener_deploy_config to_c(const DeployConfig& cfg);
dener_run_config to_c(const run::RunConfig& cfg);

// Read the caller's struct (struct_size checked; fields past the caller's size keep their
// defaults, or base's) and validate it; throw on error.
WorldConfig from_c(const dener_world_config* cfg);
VecEnvOptions from_c(const dener_vecenv_config* cfg);
learn::TrainerConfig from_c(const dener_trainer_config* cfg);
DeployConfig from_c(const dener_deploy_config* cfg, const DeployConfig& base);
run::RunConfig from_c(const dener_run_config* cfg);

// Fill a caller's config struct with defaults (the *_config_default calls): the boundary's rule,
// with the argument named "cfg" as dener.h names it.
template <class T>
void write_default(T* cfg, size_t struct_size, boundary::EarlierSizes earlier, const T& defaults) {
  boundary::write_default(cfg, "cfg", struct_size, earlier, defaults);
}

}  // namespace dener::capi
