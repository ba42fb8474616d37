// A config table (field.hpp) against its C struct: the C member type of each row, copies between
// a table's C++ values and the C struct, the compile-time tie between the two, and the table's
// checks of a C struct's values. Used by libdener (capi/src/convert.cpp), libdener_render and
// libdener_dds (their options); needs dener.h (the checks throw Error), so never core.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <string>
#include <type_traits>

#include "dener/boundary/error.hpp"
#include "dener/boundary/field.hpp"
#include "dener/dener.h"

namespace dener::boundary {

// The C member type of a row's type: bool and enums are int32_t, std::array<E, N> is E[N],
// everything else itself.
template <class T>
struct c_type {
  using type = std::conditional_t<std::is_same_v<T, bool> || std::is_enum_v<T>, int32_t, T>;
};
template <class E, size_t N>
struct c_type<std::array<E, N>> {
  using type = E[N];
};
template <class T>
using c_type_t = typename c_type<T>::type;

// d = s between a row's C++ value and its C member, either way.
template <class D, class S>
void assign(D& d, const S& s) {
  if constexpr (std::is_same_v<S, bool>)
    d = s ? 1 : 0;
  else if constexpr (std::is_same_v<D, bool>)
    d = s != 0;
  else
    d = static_cast<D>(s);
}
template <class E, size_t N>
void assign(E (&d)[N], const std::array<E, N>& s) {
  std::copy(s.begin(), s.end(), d);
}
template <class E, size_t N>
void assign(std::array<E, N>& d, const E (&s)[N]) {
  std::copy(s, s + N, d.begin());
}

// Checks one C member against its row; throws Error(DENER_ERR_INVALID_ARGUMENT) with
// "<prefix><name> = <value> <rule>", e.g. "opts->width = 3 is outside [16, 8192]".
template <class T>
void check_c_field(const char* prefix, const char* name, const c_type_t<T>& v, double lo, double hi, Range range,
                   Names names) {
  std::string p = field_problem<T>(name, v, lo, hi, range, names);
  if (!p.empty()) fail(DENER_ERR_INVALID_ARGUMENT, prefix + p);
}

}  // namespace dener::boundary

// Copies of one row: the C struct `o` from the C++ values `c`, and back.
#define DENER_FIELD_TO_C(type, name, def, lo, hi, range, names, doc) ::dener::boundary::assign(o.name, c.name);
#define DENER_FIELD_FROM_C(type, name, def, lo, hi, range, names, doc) ::dener::boundary::assign(c.name, o.name);

// The table's check of one row of a C struct `c`, inside a function with `kPrefix` (what goes
// before the field's name in the message: "opts->", or "").
#define DENER_FIELD_CHECK_C(type, name, def, lo, hi, range, names, doc) \
  ::dener::boundary::check_c_field<type>(kPrefix, #name, c.name, lo, hi, ::dener::boundary::Range::range, names);

// ----- the compile-time tie between a table and its C struct ----------------------------------
// DENER_TABLE_MATCHES(TABLE, STRUCT) at namespace scope fails the build unless:
//  - every row names a member of STRUCT of the C type its row type maps to (c_type_t);
//  - the rows are in the members' order (increasing offsets);
//  - a structured binding with exactly struct_size plus one name per row compiles, which it
//    does only if the struct has no member the table lacks.
#define DENER_FIELD_SAME_TYPE(type, name, def, lo, hi, range, names, doc)                              \
  static_assert(std::is_same_v<decltype(CStruct::name), ::dener::boundary::c_type_t<type>>,            \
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
