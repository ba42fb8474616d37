#include "convert.hpp"

#include <algorithm>
#include <array>
#include <type_traits>

namespace dener::capi {
namespace {
using namespace ::dener::core::learn;  // the trainer table's enum names

// ----- one member at a time ----------------------------------------------------------------

// The C member type of a table's core type: bool and enums are int32_t, Real3 is double[3].
template <class T>
struct c_type {
  using type = std::conditional_t<std::is_same_v<T, bool> || std::is_enum_v<T>, int32_t, T>;
};
template <>
struct c_type<Real3> {
  using type = double[3];
};
template <class T>
using c_type_t = typename c_type<T>::type;

template <class D, class S>
void assign(D& d, const S& s) {
  if constexpr (std::is_same_v<S, bool>)
    d = s ? 1 : 0;
  else if constexpr (std::is_same_v<D, bool>)
    d = s != 0;
  else
    d = static_cast<D>(s);
}
inline void assign(double (&d)[3], const Real3& s) { std::copy(s.begin(), s.end(), d); }
inline void assign(Real3& d, const double (&s)[3]) { std::copy(s, s + 3, d.begin()); }

#define DENER_FIELD_TO_C(type, name, def, lo, hi, range, names, doc) assign(o.name, c.name);
#define DENER_FIELD_FROM_C(type, name, def, lo, hi, range, names, doc) assign(c.name, o.name);

// ----- the compile-time tie between each table and dener.h ------------------------------------
// Inside a function with `using CStruct = <the C struct>;`:
//  - every row names a member of CStruct of the C type its core type maps to;
//  - the rows are in the members' order (increasing offsets);
//  - a structured binding with exactly struct_size plus one name per row compiles only if the
//    struct has no member the table lacks.
#define DENER_FIELD_SAME_TYPE(type, name, def, lo, hi, range, names, doc)                   \
  static_assert(std::is_same_v<decltype(CStruct::name), c_type_t<type>>, \
                "the C member " #name " has another type than its config table row");
#define DENER_FIELD_OFFSET(type, name, def, lo, hi, range, names, doc) offsetof(CStruct, name),
#define DENER_FIELD_BIND(type, name, def, lo, hi, range, names, doc) , name
#define DENER_TABLE_MATCHES(TABLE, STRUCT)                                                       \
  [[maybe_unused]] void table_matches_##STRUCT(STRUCT& s) {                                      \
    using CStruct = STRUCT;                                                                      \
    TABLE(DENER_FIELD_SAME_TYPE)                                                                 \
    constexpr size_t offsets[] = {TABLE(DENER_FIELD_OFFSET)};                                    \
    static_assert(std::is_sorted(std::begin(offsets), std::end(offsets)),                        \
                  "the rows of a config table are not in the order of the C struct's members");  \
    [[maybe_unused]] auto& [struct_size TABLE(DENER_FIELD_BIND)] = s;                            \
  }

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
      from_c_fields(read_sized(user, kTrainerConfigV1Size, to_c(learn::TrainerConfig{}), "trainer config")));
}
DeployConfig from_c(const dener_deploy_config* user, const DeployConfig& base) {
  return validated(from_c_fields(read_sized(user, kDeployConfigV1Size, to_c(base), "cfg")));
}
run::RunConfig from_c(const dener_run_config* user) {
  return validated(from_c_fields(read_sized(user, kRunConfigV1Size, to_c(run::RunConfig{}), "run config")));
}

}  // namespace dener::capi
