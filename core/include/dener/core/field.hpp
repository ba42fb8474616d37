// The machinery of the config tables. Each config struct is described once, by an X-macro
// table beside its definition (DENER_WORLD_FIELDS in config.hpp, DENER_VECENV_FIELDS in
// vecenv.hpp, DENER_TRAINER_FIELDS in learn/trainer_config.hpp, DENER_DEPLOY_FIELDS in
// deploy.hpp), one row per field of the matching C struct in dener.h, in its order:
//
//   X(type, name, default, lo, hi, range, names, doc)
//
//   type     the core member's type: int32_t, int64_t, uint64_t, double, bool, Real3 or an
//            `enum class : int32_t` (the C member is int32_t for bool and enums, double[3]
//            for Real3)
//   name     the member's name, the same in core, in dener.h, in JSON and TOML files
//   default  its default value
//   lo, hi   the valid range (see Range); enums take 0 .. (number of names - 1) and ignore them
//   range    a Range enumerator without the prefix: any, closed or above
//   names    enums: the array of their names by value (names[value]); kNoNames otherwise
//   doc      one line, shown by dener_config_field_info_get and `dener config`
//
// From a table come: the struct's members and defaults (DENER_FIELD_MEMBER), the per-field
// validation and its messages (check_field), the JSON of policy and checkpoint files
// (learn/config_json.cpp), the conversion to and from the C structs and the C ABI's reflection
// (capi/src/config_tables.hpp), and through that reflection the CLI's TOML keys and --set,
// and the bindings' config classes. Rules that relate two fields stay in code, after the table's
// checks (validate() of each struct).
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <type_traits>

#include "dener/core/error.hpp"

namespace dener::core {

using Real3 = std::array<double, 3>;
using Names = std::span<const char* const>;
inline constexpr Names kNoNames{};
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// How a value is bounded. Integers: `closed` means lo <= v <= hi, `any` means any value.
// Reals are always finite, and: any (no bound), closed (lo <= v <= hi), above (lo < v <= hi).
// An infinite hi means no upper bound. Enums: a value with a name. bools: anything.
enum class Range : int32_t { any = 0, closed = 1, above = 2 };

// The field types of the C ABI (dener_field_type in dener.h has the same values).
enum class FieldType : int32_t { i32 = 0, i64 = 1, u64 = 2, f64 = 3, boolean = 4, enumeration = 5 };

template <class T>
constexpr FieldType field_type_of() {
  if constexpr (std::is_same_v<T, bool>) return FieldType::boolean;
  else if constexpr (std::is_enum_v<T>) return FieldType::enumeration;
  else if constexpr (std::is_same_v<T, int32_t>) return FieldType::i32;
  else if constexpr (std::is_same_v<T, int64_t>) return FieldType::i64;
  else if constexpr (std::is_same_v<T, uint64_t>) return FieldType::u64;
  else if constexpr (std::is_same_v<T, double> || std::is_same_v<T, Real3>) return FieldType::f64;
  else static_assert(sizeof(T) == 0, "a config field of a type the tables do not know");
}

// Elements of a field: 3 for Real3, else 1.
template <class T>
constexpr int32_t field_count_of() {
  return std::is_same_v<T, Real3> ? 3 : 1;
}

// A value as short text that reads back exactly ("0.1", "1e+308", "nan").
inline std::string number_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// What a real field must be, e.g. "must be in (0, 1]", "must be > 0", "must be >= 0".
inline std::string real_rule(double lo, double hi, Range range) {
  if (range == Range::any) return "must be finite";
  const bool open = range == Range::above;
  if (std::isinf(hi)) return std::string(open ? "must be > " : "must be >= ") + number_text(lo);
  return std::string("must be in ") + (open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + "]";
}

namespace field_detail {

[[noreturn]] inline void reject(const char* what, const std::string& name, const std::string& value,
                                const std::string& rule) {
  invalid(std::string(what) + ": " + name + " = " + value + " " + rule);
}

inline void check_real(const char* what, const std::string& name, double v, double lo, double hi, Range range) {
  if (!std::isfinite(v)) reject(what, name, number_text(v), "is not finite");
  const bool ok = range == Range::any || ((range == Range::closed ? v >= lo : v > lo) && v <= hi);
  if (!ok) reject(what, name, number_text(v), real_rule(lo, hi, range));
}

inline std::string enum_choices(Names names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i)
    s += (i ? ", " : "") + std::to_string(i) + " (" + names[i] + ")";
  return s;
}

}  // namespace field_detail

// Checks one field's value against its table row; throws Error(invalid_argument) with
// "<what>: <name> = <value> <rule>", e.g. "world config: n_pursuers = 0 is outside [1, 10000]".
template <class T>
void check_field(const char* what, const char* name, const T& v, double lo, double hi, Range range, Names names) {
  using field_detail::reject;
  if constexpr (std::is_same_v<T, bool>) {
    (void)v, (void)lo, (void)hi, (void)range, (void)names;
  } else if constexpr (std::is_enum_v<T>) {
    const auto i = static_cast<int64_t>(v);
    if (i < 0 || i >= static_cast<int64_t>(names.size()))
      reject(what, name, std::to_string(i), "is not one of " + field_detail::enum_choices(names));
  } else if constexpr (std::is_integral_v<T>) {
    (void)names;
    if (range == Range::any) return;
    // The bounds are exact in a double for every range the tables use (|bound| <= 2^53).
    if (static_cast<double>(v) < lo || static_cast<double>(v) > hi)
      reject(what, name, std::to_string(v),
             "is outside [" + std::to_string(static_cast<int64_t>(lo)) + ", " + std::to_string(static_cast<int64_t>(hi)) + "]");
  } else if constexpr (std::is_same_v<T, Real3>) {
    (void)names;
    for (size_t k = 0; k < 3; ++k)
      field_detail::check_real(what, std::string(name) + "[" + std::to_string(k) + "]", v[k], lo, hi, range);
  } else {
    (void)names;
    field_detail::check_real(what, name, v, lo, hi, range);
  }
}

// A field's value as doubles (count elements): the defaults the C reflection reports.
template <class T>
void field_to_doubles(const T& v, double* out) {
  if constexpr (std::is_same_v<T, Real3>) {
    for (size_t k = 0; k < 3; ++k) out[k] = v[k];
  } else {
    out[0] = static_cast<double>(v);
  }
}

}  // namespace dener::core

// The struct member of a table row (`type name = default;`).
#define DENER_FIELD_MEMBER(type, name, def, lo, hi, range, names, doc) type name = def;
// The table's check of a row, inside a validate(const Cfg& c) with `kWhat` naming the struct.
#define DENER_FIELD_CHECK(type, name, def, lo, hi, range, names, doc) \
  ::dener::core::check_field(kWhat, #name, c.name, lo, hi, ::dener::core::Range::range, names);
