// The C ABI's reflection of the config tables (dener_config_field_*): one row per field, built
// once from the same X-macro tables that define the structs, their defaults and validation.
#include <array>
#include <cstddef>
#include <vector>

#include "convert.hpp"
#include "guard.hpp"

namespace dener::capi {
namespace {
using namespace ::dener::core::learn;  // the trainer table's enum names
namespace core = ::dener::core;

struct Row {
  dener_config_field_info info{};
  std::array<double, 3> defaults{};
};

struct Table {
  const char* name;
  size_t struct_size;
  std::vector<Row> rows;
};

template <class T>
Row make_row(const char* name, const char* doc, size_t offset, size_t size, double lo, double hi, core::Range range,
             core::Names names, const T& default_value) {
  Row r;
  dener_config_field_info& i = r.info;
  i.struct_size = sizeof(i);
  i.name = name;
  i.doc = doc;
  i.value_type = static_cast<int32_t>(core::field_type_of<T>());
  i.count = core::field_count_of<T>();
  i.offset = static_cast<uint32_t>(offset);
  i.size = static_cast<uint32_t>(size);
  i.range = static_cast<int32_t>(range);
  i.min = lo;
  i.max = hi;
  if constexpr (std::is_enum_v<T>) {
    i.range = DENER_RANGE_CLOSED;
    i.min = 0;
    i.max = static_cast<double>(names.size()) - 1;
    i.n_names = static_cast<int32_t>(names.size());
    i.names = names.data();
  } else if constexpr (std::is_same_v<T, bool>) {
    i.range = DENER_RANGE_ANY;
  }
  core::field_to_doubles(default_value, r.defaults.data());
  return r;
}

// Inside a function with `using CStruct = ...;` and `const Core d{};` (the defaults).
#define DENER_FIELD_ROW(type, name, def, lo, hi, range, names, doc)                                          \
  t.rows.push_back(make_row<type>(#name, doc, offsetof(CStruct, name), sizeof(CStruct::name), lo, hi,   \
                                  core::Range::range, names, d.name));

#define DENER_TABLE(TABLE, NAME, CORE, CSTRUCT) \
  [] {                                          \
    using CStruct = CSTRUCT;                    \
    const CORE d{};                             \
    Table t{NAME, sizeof(CStruct), {}};         \
    TABLE(DENER_FIELD_ROW)                      \
    for (Row& r : t.rows) r.info.default_value = r.defaults.data(); \
    return t;                                   \
  }()

const std::array<Table, DENER_CONFIG_KIND_COUNT>& tables() {
  static const std::array<Table, DENER_CONFIG_KIND_COUNT> all = {
      DENER_TABLE(DENER_WORLD_FIELDS, "world", core::WorldConfig, dener_world_config),
      DENER_TABLE(DENER_VECENV_FIELDS, "vecenv", core::VecEnvOptions, dener_vecenv_config),
      DENER_TABLE(DENER_TRAINER_FIELDS, "trainer", core::learn::TrainerConfig, dener_trainer_config),
      DENER_TABLE(DENER_DEPLOY_FIELDS, "deploy", core::DeployConfig, dener_deploy_config),
      DENER_TABLE(DENER_RUN_FIELDS, "run", core::run::RunConfig, dener_run_config),
  };
  return all;
}

static_assert(DENER_CONFIG_WORLD == 0 && DENER_CONFIG_VECENV == 1 && DENER_CONFIG_TRAINER == 2 &&
                  DENER_CONFIG_DEPLOY == 3 && DENER_CONFIG_RUN == 4,
              "tables() is indexed by dener_config_kind");
static_assert(DENER_FIELD_INT32 == static_cast<int>(core::FieldType::i32) &&
                  DENER_FIELD_ENUM == static_cast<int>(core::FieldType::enumeration) &&
                  DENER_FIELD_BOOL == static_cast<int>(core::FieldType::boolean) &&
                  DENER_FIELD_DOUBLE == static_cast<int>(core::FieldType::f64),
              "dener_field_type and core::FieldType differ");
static_assert(DENER_RANGE_ABOVE == static_cast<int>(core::Range::above) &&
                  DENER_RANGE_CLOSED == static_cast<int>(core::Range::closed),
              "dener_field_range and core::Range differ");

const Table& table_of(int32_t kind) {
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
using dener::capi::Table;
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
    const Table& t = table_of(kind);
    const size_t size = dener::capi::output_size(info, sizeof(dener_config_field_info), "info");
    if (index < 0 || static_cast<size_t>(index) >= t.rows.size())
      core::invalid("index = " + std::to_string(index) + " is outside [0, " + std::to_string(t.rows.size() - 1) +
                    "] for the " + t.name + " config");
    dener::capi::write_sized(info, t.rows[static_cast<size_t>(index)].info, size);
  });
}

DENER_API dener_status dener_config_kind_get(int32_t kind, const char** name, size_t* struct_size) {
  return guard(__func__, [&] {
    const Table& t = table_of(kind);
    if (name) *name = t.name;
    if (struct_size) *struct_size = t.struct_size;
  });
}

}  // extern "C"
