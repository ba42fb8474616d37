// The machinery of the config tables, shared by the three libraries with a C ABI and by core.
// Each config struct is described once, by an X-macro table beside the code that owns it
// (DENER_WORLD_FIELDS in core's config.hpp, ..., DENER_RENDER_OPTIONS_FIELDS in
// frontends/render/src, DENER_DDS_OPTIONS_FIELDS in frontends/dds/src), one row per member of
// the matching C struct, in its order:
//
//   X(type, name, default, lo, hi, range, names, doc)
//
//   type     the field's type, which also fixes the C member's (c_type_t in field_c.hpp):
//              int32_t, int64_t, uint64_t, uint32_t, double  the same C type
//              bool, an `enum class : int32_t`              an int32_t member
//              Real2, Real3, Rgb (std::array<E, N>)          E[N] (double[2], double[3], uint8_t[3])
//              String (const char*)                          a NUL-terminated string or NULL
//              StringList (const char* const*)               an array of strings whose length is
//                                                            the int32_t row right after it
//   name     the member's name, the same in C, in core, in JSON and TOML files and the bindings
//   default  its default value
//   lo, hi   the valid range (see Range); strings: the bounds of their length in bytes; enums
//            take 0 .. (number of names - 1) and ignore them
//   range    a Range enumerator without the prefix: any, closed or above
//   names    enums: the array of their names by value (names[value]); kNoNames otherwise
//   doc      one line, shown by the reflection (dener_config_field_info; Python's describe())
//
// This header needs nothing but the standard library: core includes it (through
// dener/core/field.hpp) and so must never see dener.h. What ties a table to its C struct, its
// C-side checks and its reflection need dener.h and live in field_c.hpp and field_reflect.hpp.
// Rules that relate two fields stay in code, after the table's checks (each struct's validate).
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <type_traits>

namespace dener::boundary {

using Real2 = std::array<double, 2>;
using Real3 = std::array<double, 3>;
using Rgb = std::array<uint8_t, 3>;
using String = const char*;
using StringList = const char* const*;
using Names = std::span<const char* const>;
inline constexpr Names kNoNames{};
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// How a value is bounded. Integers: `closed` means lo <= v <= hi, `any` means any value.
// Reals are always finite, and: any (no bound), closed (lo <= v <= hi), above (lo < v <= hi).
// An infinite hi means no upper bound. Enums: a value with a name. bools: `any` takes any value
// (core's bool, a C int32_t read as 0 / non-zero), `closed` only 0 and 1 (render.h's flags).
// Strings: `closed` bounds a non-NULL string's length, lo <= strlen <= hi; NULL always passes.
enum class Range : int32_t { any = 0, closed = 1, above = 2 };

// The field types of the C ABI (dener_field_type in dener.h has the same values; append only).
enum class FieldType : int32_t {
  i32 = 0,
  i64 = 1,
  u64 = 2,
  f64 = 3,
  boolean = 4,
  enumeration = 5,
  u8 = 6,
  u32 = 7,
  string = 8,
  string_list = 9,
};

namespace field_detail {
template <class T>
struct array_traits {
  static constexpr bool is_array = false;
  using element = T;
  static constexpr int32_t count = 1;
};
template <class E, size_t N>
struct array_traits<std::array<E, N>> {
  static constexpr bool is_array = true;
  using element = E;
  static constexpr int32_t count = static_cast<int32_t>(N);
};
}  // namespace field_detail

// The type of one element of a field of type T (a std::array's element type, else T).
template <class T>
using field_element_t = typename field_detail::array_traits<T>::element;

// Elements of a field: N for std::array<E, N>, else 1.
template <class T>
constexpr int32_t field_count_of() {
  return field_detail::array_traits<T>::count;
}

template <class T>
constexpr FieldType field_type_of() {
  using E = field_element_t<T>;
  if constexpr (std::is_same_v<E, bool>) return FieldType::boolean;
  else if constexpr (std::is_enum_v<E>) return FieldType::enumeration;
  else if constexpr (std::is_same_v<E, int32_t>) return FieldType::i32;
  else if constexpr (std::is_same_v<E, int64_t>) return FieldType::i64;
  else if constexpr (std::is_same_v<E, uint64_t>) return FieldType::u64;
  else if constexpr (std::is_same_v<E, uint32_t>) return FieldType::u32;
  else if constexpr (std::is_same_v<E, uint8_t>) return FieldType::u8;
  else if constexpr (std::is_same_v<E, double>) return FieldType::f64;
  else if constexpr (std::is_same_v<E, String>) return FieldType::string;
  else if constexpr (std::is_same_v<E, StringList>) return FieldType::string_list;
  else static_assert(sizeof(E) == 0, "a config field of a type the tables do not know");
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

// "name" or "name[index]" (index >= 0: an element of an array field).
inline std::string label(const char* name, int index) {
  return index < 0 ? std::string(name) : std::string(name) + "[" + std::to_string(index) + "]";
}

inline std::string problem(const char* name, int index, const std::string& value, const std::string& rule) {
  return label(name, index) + " = " + value + " " + rule;
}

inline std::string real_problem(const char* name, int index, double v, double lo, double hi, Range range) {
  if (!std::isfinite(v)) return problem(name, index, number_text(v), "is not finite");
  const bool ok = range == Range::any || ((range == Range::closed ? v >= lo : v > lo) && v <= hi);
  return ok ? std::string() : problem(name, index, number_text(v), real_rule(lo, hi, range));
}

template <class I>
std::string integer_problem(const char* name, int index, I v, double lo, double hi, Range range) {
  if (range == Range::any) return {};
  // The bounds are exact in a double for every range the tables use (|bound| <= 2^53).
  if (static_cast<double>(v) >= lo && static_cast<double>(v) <= hi) return {};
  return problem(name, index, std::to_string(v),
                 "is outside [" + std::to_string(static_cast<int64_t>(lo)) + ", " +
                     std::to_string(static_cast<int64_t>(hi)) + "]");
}

inline std::string enum_choices(Names names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + std::to_string(i) + " (" + names[i] + ")";
  return s;
}

inline std::string string_problem(const char* name, const char* s, double lo, double hi, Range range) {
  if (!s || range != Range::closed) return {};
  // Read at most hi + 1 bytes: a caller's string need not be terminated within reach.
  const size_t max = std::isinf(hi) ? std::numeric_limits<size_t>::max() - 1 : static_cast<size_t>(hi);
  const size_t n = strnlen(s, max + 1);
  if (n > max) return std::string(name) + " is longer than " + std::to_string(max) + " bytes";
  if (static_cast<double>(n) < lo)
    return std::string(name) + " = \"" + std::string(s, n) + "\" is shorter than " +
           std::to_string(static_cast<int64_t>(lo)) + " bytes";
  return {};
}

// One element (E: the element type of the row's type) held as V: E itself on core's side, its
// C type (int32_t for bool and enums) on the C side.
template <class E, class V>
std::string element_problem(const char* name, int index, const V& v, double lo, double hi, Range range,
                            Names names) {
  if constexpr (std::is_same_v<E, bool>) {
    if constexpr (std::is_same_v<V, bool>) {
      return {};
    } else {
      if (range != Range::closed || v == 0 || v == 1) return {};
      return problem(name, index, std::to_string(v), "must be 0 or 1");
    }
  } else if constexpr (std::is_enum_v<E>) {
    const auto i = static_cast<int64_t>(v);
    if (i >= 0 && i < static_cast<int64_t>(names.size())) return {};
    return problem(name, index, std::to_string(i), "is not one of " + enum_choices(names));
  } else if constexpr (std::is_same_v<E, String>) {
    return string_problem(name, v, lo, hi, range);
  } else if constexpr (std::is_same_v<E, StringList>) {
    return {};  // its elements need its length, the next row: checked in code
  } else if constexpr (std::is_integral_v<E>) {
    return integer_problem(name, index, v, lo, hi, range);
  } else {
    return real_problem(name, index, v, lo, hi, range);
  }
}

}  // namespace field_detail

// What is wrong with a field's value against its table row (T: the row's type), as
// "<name> = <value> <rule>" (e.g. "n_pursuers = 0 is outside [1, 10000]"), or "" when nothing
// is. v is the value as T (core's structs) or as the C member (int32_t for bool and enums,
// E[N] for std::array<E, N>). Each library puts its words in front and throws its own error.
template <class T, class V>
std::string field_problem(const char* name, const V& v, double lo, double hi, Range range, Names names) {
  using E = field_element_t<T>;
  if constexpr (field_detail::array_traits<T>::is_array) {
    for (int k = 0; k < field_count_of<T>(); ++k) {
      std::string p = field_detail::element_problem<E>(name, k, v[k], lo, hi, range, names);
      if (!p.empty()) return p;
    }
    return {};
  } else {
    return field_detail::element_problem<E>(name, -1, v, lo, hi, range, names);
  }
}

// A field's value as doubles (count elements): the defaults the C reflection reports. A string
// or string list reports one 0: its default is NULL (the reflection has no way to give another,
// so a row with any other default does not compile: see DENER_FIELD_ROW).
template <class T>
void field_to_doubles(const T& v, double* out) {
  using E = field_element_t<T>;
  if constexpr (std::is_same_v<E, String> || std::is_same_v<E, StringList>) {
    (void)v;
    out[0] = 0.0;
  } else if constexpr (field_detail::array_traits<T>::is_array) {
    for (int k = 0; k < field_count_of<T>(); ++k) out[k] = static_cast<double>(v[static_cast<size_t>(k)]);
  } else {
    out[0] = static_cast<double>(v);
  }
}

}  // namespace dener::boundary

// The struct member of a table row (`type name = default;`).
#define DENER_FIELD_MEMBER(type, name, def, lo, hi, range, names, doc) type name = def;
