// core's side of the config tables. The machinery (the columns of a row, the types, the checks
// and their messages) is dener/boundary/field.hpp's, shared with the C ABI and the front ends;
// it needs only the standard library. core's tables are DENER_WORLD_FIELDS in config.hpp,
// DENER_VECENV_FIELDS in vecenv.hpp, DENER_TRAINER_FIELDS in learn/trainer_config.hpp,
// DENER_DEPLOY_FIELDS in deploy.hpp and DENER_RUN_FIELDS in run/run_config.hpp, one row per
// field of the matching C struct in dener.h, in its order.
//
// From a table come: the struct's members and defaults (DENER_FIELD_MEMBER), the per-field
// validation and its messages (check_field: core's Error, so core's callers and tests see the
// same exceptions as before), the JSON of policy and checkpoint files (learn/config_json.cpp),
// the conversion to and from the C structs and the C ABI's reflection (capi/src/convert.cpp,
// capi/src/reflect_api.cpp), and through that reflection the CLI's TOML keys and --set, and the
// bindings' config classes. Rules that relate two fields stay in code, after the table's checks
// (validate() of each struct).
#pragma once

#include <string>

#include "dener/boundary/field.hpp"
#include "dener/core/error.hpp"

namespace dener::core {

using boundary::kInf;
using boundary::kNoNames;
using boundary::Names;
using boundary::Range;
using boundary::Real3;

// Checks one field's value against its table row; throws Error(invalid_argument) with
// "<what>: <name> = <value> <rule>", e.g. "world config: n_pursuers = 0 is outside [1, 10000]".
template <class T>
void check_field(const char* what, const char* name, const T& v, double lo, double hi, Range range, Names names) {
  std::string problem = boundary::field_problem<T>(name, v, lo, hi, range, names);
  if (!problem.empty()) invalid(std::string(what) + ": " + problem);
}

}  // namespace dener::core

// The table's check of a row, inside a validate(const Cfg& c) with `kWhat` naming the struct.
#define DENER_FIELD_CHECK(type, name, def, lo, hi, range, names, doc) \
  ::dener::core::check_field(kWhat, #name, c.name, lo, hi, ::dener::core::Range::range, names);
