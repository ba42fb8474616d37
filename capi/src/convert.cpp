#include "convert.hpp"

#include "dener/boundary/field_c.hpp"

namespace dener::capi {
namespace {
using namespace ::dener::core::learn;  // the trainer table's enum names

// The copies of one member (DENER_FIELD_TO_C / DENER_FIELD_FROM_C, assign) and the
// compile-time tie between each table and dener.h (DENER_TABLE_MATCHES) are the boundary's,
// dener/boundary/field_c.hpp: the same for the front ends' option structs.
DENER_TABLE_MATCHES(DENER_WORLD_FIELDS, dener_world_config)
DENER_TABLE_MATCHES(DENER_VECENV_FIELDS, dener_vecenv_config)
DENER_TABLE_MATCHES(DENER_TRAINER_FIELDS, dener_trainer_config)
DENER_TABLE_MATCHES(DENER_DEPLOY_FIELDS, dener_deploy_config)
DENER_TABLE_MATCHES(DENER_RUN_FIELDS, dener_run_config)

// Conversions of one struct, both ways.
#define DENER_CONVERSIONS(TABLE, CORE, CSTRUCT)   \
  CSTRUCT to_c_fields(const CORE& c) {            \
    CSTRUCT o{};                                  \
    o.struct_size = sizeof(o);                    \
    TABLE(DENER_FIELD_TO_C)                       \
    return o;                                     \
  }                                               \
  CORE from_c_fields(const CSTRUCT& o) {          \
    CORE c;                                       \
    TABLE(DENER_FIELD_FROM_C)                     \
    return c;                                     \
  }

DENER_CONVERSIONS(DENER_WORLD_FIELDS, WorldConfig, dener_world_config)
DENER_CONVERSIONS(DENER_VECENV_FIELDS, VecEnvOptions, dener_vecenv_config)
DENER_CONVERSIONS(DENER_TRAINER_FIELDS, learn::TrainerConfig, dener_trainer_config)
DENER_CONVERSIONS(DENER_DEPLOY_FIELDS, DeployConfig, dener_deploy_config)
DENER_CONVERSIONS(DENER_RUN_FIELDS, run::RunConfig, dener_run_config)

template <class Core>
Core validated(const Core& c) {
  validate(c);
  return c;
}

}  // namespace

dener_world_config to_c(const WorldConfig& c) { return to_c_fields(c); }
dener_vecenv_config to_c(const VecEnvOptions& c) { return to_c_fields(c); }
dener_trainer_config to_c(const learn::TrainerConfig& c) { return to_c_fields(c); }
dener_deploy_config to_c(const DeployConfig& c) { return to_c_fields(c); }
dener_run_config to_c(const run::RunConfig& c) { return to_c_fields(c); }

WorldConfig from_c(const dener_world_config* user) {
  return validated(from_c_fields(read_sized(user, kWorldConfigV1Size, to_c(WorldConfig{}), "world config")));
}
VecEnvOptions from_c(const dener_vecenv_config* user) {
  return validated(from_c_fields(read_sized(user, kVecenvConfigV1Size, to_c(VecEnvOptions{}), "vecenv config")));
}
learn::TrainerConfig from_c(const dener_trainer_config* user) {
  return validated(
      from_c_fields(read_sized(user, kTrainerConfigSizes, to_c(learn::TrainerConfig{}), "trainer config")));
}
DeployConfig from_c(const dener_deploy_config* user, const DeployConfig& base) {
  return validated(from_c_fields(read_sized(user, kDeployConfigV1Size, to_c(base), "cfg")));
}
run::RunConfig from_c(const dener_run_config* user) {
  return validated(from_c_fields(read_sized(user, kRunConfigV1Size, to_c(run::RunConfig{}), "run config")));
}

}  // namespace dener::capi
