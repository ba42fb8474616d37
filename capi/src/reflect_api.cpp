// The C ABI's reflection of the config tables (dener_config_field_*): one row per field, built
// once from the same X-macro tables that define the structs, their defaults and validation
// (the rows and their rules are the boundary's, dener/boundary/field_reflect.hpp, which the
// front ends' options reflection uses too).
#include <array>
#include <string>

#include "convert.hpp"
#include "dener/boundary/field_reflect.hpp"
#include "guard.hpp"

namespace dener::capi {
namespace {
using namespace ::dener::core::learn;  // the trainer table's enum names
namespace core = ::dener::core;

using boundary::ReflectedTable;

// The rows come from the core structs' defaults (each table's DENER_FIELD_MEMBER).
const std::array<ReflectedTable, DENER_CONFIG_KIND_COUNT>& tables() {
  static const std::array<ReflectedTable, DENER_CONFIG_KIND_COUNT> all = {
      DENER_REFLECT_TABLE(DENER_WORLD_FIELDS, "world", core::WorldConfig, dener_world_config),
      DENER_REFLECT_TABLE(DENER_VECENV_FIELDS, "vecenv", core::VecEnvOptions, dener_vecenv_config),
      DENER_REFLECT_TABLE(DENER_TRAINER_FIELDS, "trainer", core::learn::TrainerConfig, dener_trainer_config),
      DENER_REFLECT_TABLE(DENER_DEPLOY_FIELDS, "deploy", core::DeployConfig, dener_deploy_config),
      DENER_REFLECT_TABLE(DENER_RUN_FIELDS, "run", core::run::RunConfig, dener_run_config),
  };
  return all;
}

static_assert(DENER_CONFIG_WORLD == 0 && DENER_CONFIG_VECENV == 1 && DENER_CONFIG_TRAINER == 2 &&
                  DENER_CONFIG_DEPLOY == 3 && DENER_CONFIG_RUN == 4,
              "tables() is indexed by dener_config_kind");
static_assert(DENER_FIELD_INT32 == static_cast<int>(boundary::FieldType::i32) &&
                  DENER_FIELD_INT64 == static_cast<int>(boundary::FieldType::i64) &&
                  DENER_FIELD_UINT64 == static_cast<int>(boundary::FieldType::u64) &&
                  DENER_FIELD_DOUBLE == static_cast<int>(boundary::FieldType::f64) &&
                  DENER_FIELD_BOOL == static_cast<int>(boundary::FieldType::boolean) &&
                  DENER_FIELD_ENUM == static_cast<int>(boundary::FieldType::enumeration) &&
                  DENER_FIELD_UINT8 == static_cast<int>(boundary::FieldType::u8) &&
                  DENER_FIELD_UINT32 == static_cast<int>(boundary::FieldType::u32) &&
                  DENER_FIELD_STRING == static_cast<int>(boundary::FieldType::string) &&
                  DENER_FIELD_STRING_LIST == static_cast<int>(boundary::FieldType::string_list),
              "dener_field_type and boundary::FieldType differ");
static_assert(DENER_RANGE_ANY == static_cast<int>(boundary::Range::any) &&
                  DENER_RANGE_ABOVE == static_cast<int>(boundary::Range::above) &&
                  DENER_RANGE_CLOSED == static_cast<int>(boundary::Range::closed),
              "dener_field_range and boundary::Range differ");

const ReflectedTable& table_of(int32_t kind) {
  if (kind < 0 || kind >= DENER_CONFIG_KIND_COUNT)
    core::invalid("kind = " + std::to_string(kind) + " is not a dener_config_kind (0 .. " +
                  std::to_string(DENER_CONFIG_KIND_COUNT - 1) + ")");
  return tables()[static_cast<size_t>(kind)];
}

}  // namespace
}  // namespace dener::capi

using dener::capi::guard;
using dener::capi::require_not_null;
using dener::capi::table_of;
using dener::capi::ReflectedTable;
namespace core = dener::core;

extern "C" {

DENER_API dener_status dener_config_field_count(int32_t kind, int32_t* count) {
  return guard(__func__, [&] {
    require_not_null(count, "count");
    *count = static_cast<int32_t>(table_of(kind).rows.size());
  });
}

DENER_API dener_status dener_config_field_info_get(int32_t kind, int32_t index, dener_config_field_info* info) {
  return guard(__func__, [&] {
    const ReflectedTable& t = table_of(kind);
    dener::boundary::field_info_get(t, index, info, std::string("the ") + t.name + " config");
  });
}

DENER_API dener_status dener_config_kind_get(int32_t kind, const char** name, size_t* struct_size) {
  return guard(__func__, [&] {
    const ReflectedTable& t = table_of(kind);
    if (name) *name = t.name;
    if (struct_size) *struct_size = t.struct_size;
  });
}

}  // extern "C"
