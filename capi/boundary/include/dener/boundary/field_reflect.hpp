// The C ABI's reflection of a config table: one dener_config_field_info per row, built once from
// the same X-macro table that gives the struct its defaults and checks. libdener reports its
// five config structs through dener_config_field_info_get, libdener_render its options through
// dener_render_options_field_info_get, libdener_dds through dener_dds_options_field_info_get;
// all three with the helpers below, so the rules (what a type reports as range, count and
// default; the index and struct_size checks) are written once.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dener/boundary/error.hpp"
#include "dener/boundary/field.hpp"
#include "dener/boundary/struct_size.hpp"
#include "dener/dener.h"

namespace dener::boundary {

struct ReflectedRow {
  dener_config_field_info info{};
  std::array<double, 3> defaults{};  // info.default_value points here
};

struct ReflectedTable {
  const char* name;    // "world", ..., "render options", "dds options"
  size_t struct_size;  // sizeof the C struct
  std::vector<ReflectedRow> rows;
};

template <class T>
ReflectedRow make_row(const char* name, const char* doc, size_t offset, size_t size, double lo, double hi,
                      Range range, Names names, const T& default_value) {
  static_assert(field_count_of<T>() <= 3, "ReflectedRow holds at most 3 default values");
  ReflectedRow r;
  dener_config_field_info& i = r.info;
  i.struct_size = sizeof(i);
  i.name = name;
  i.doc = doc;
  i.value_type = static_cast<int32_t>(field_type_of<T>());
  i.count = field_count_of<T>();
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
  }
  field_to_doubles(default_value, r.defaults.data());
  return r;
}

// Points each row's default_value at its own defaults, once the rows stay where they are.
inline ReflectedTable finish(ReflectedTable t) {
  for (ReflectedRow& r : t.rows) r.info.default_value = r.defaults.data();
  return t;
}

// Row `index` of t into *info (the caller sets info->struct_size). what names the struct in the
// message of a bad index: "index = 40 is outside [0, 34] for <what>".
inline void field_info_get(const ReflectedTable& t, int32_t index, dener_config_field_info* info,
                           const std::string& what) {
  const size_t size = output_size(info, sizeof(dener_config_field_info), "info");
  if (index < 0 || static_cast<size_t>(index) >= t.rows.size())
    fail(DENER_ERR_INVALID_ARGUMENT, "index = " + std::to_string(index) + " is outside [0, " +
                                         std::to_string(t.rows.size() - 1) + "] for " + what);
  write_sized(info, t.rows[static_cast<size_t>(index)].info, size);
}

}  // namespace dener::boundary

// One row into `dener_table_`, inside DENER_REFLECT_TABLE (which has `using CStruct = ...;` and
// `dener_defaults_`, a struct with the table's members and defaults). A string's default must be
// nullptr: the reflection has no way to report another.
#define DENER_FIELD_ROW(type, name, def, lo, hi, range, names, doc)                                   \
  static_assert((!std::is_same_v<type, ::dener::boundary::String> &&                                \
                 !std::is_same_v<type, ::dener::boundary::StringList>) ||                            \
                    std::is_null_pointer_v<decltype(def)>,                                          \
                "a string field's default must be nullptr");                                       \
  dener_table_.rows.push_back(::dener::boundary::make_row<type>(                                    \
      #name, doc, offsetof(CStruct, name), sizeof(CStruct::name), lo, hi, ::dener::boundary::Range::range, names, \
      dener_defaults_.name));

// The ReflectedTable of TABLE (an expression): NAME, DEFAULTS (the C++ struct of the table's
// values, DENER_FIELD_MEMBER), CSTRUCT (the C struct). The names inside are unusual so that they
// shadow nothing where it is used.
#define DENER_REFLECT_TABLE(TABLE, NAME, DEFAULTS, CSTRUCT)                        \
  [] {                                                                             \
    using CStruct = CSTRUCT;                                                       \
    const DEFAULTS dener_defaults_{};                                              \
    ::dener::boundary::ReflectedTable dener_table_{NAME, sizeof(CStruct), {}};     \
    TABLE(DENER_FIELD_ROW)                                                         \
    return ::dener::boundary::finish(std::move(dener_table_));                     \
  }()
