// TOML experiment files for the dener program: the mapping from TOML keys to the C ABI's
// config structs lives here, in one table per section, so the file loader, `--set`, the error
// messages and the JSON echo of a run all agree.
//
// Layout: one top-level table per section. Today only [world], whose keys are exactly the
// field names of dener_world_config (enums as strings: obs_mode = "local", protocol = "knn",
// ...). [train] and [eval] (issue 4) join as new sections over their own config structs.
// Unknown tables, unknown keys, wrong types and bad enum strings are errors naming the key.
#pragma once

#include <dener/dener.h>

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace dener_cli {

// Everything a config file can set. Keys absent from the file keep the library's defaults.
struct Config {
  dener_world_config world;
};

// The library's defaults (dener_world_config_default).
Config default_config();

// Reads a TOML file over cfg. Throws UsageError ("config: FILE:LINE:COL: ...") naming the
// offending key or table; cfg may be partly updated when it throws.
void load_config_file(const std::string& path, Config& cfg);

// Applies one "table.key=value" override (`--set world.n_pursuers=10`). The value is read as
// a TOML value (10, 0.5, "knn", [1.0, 0.7, 0.4]); a value that is not valid TOML is taken as a
// bare string, so `--set world.protocol=knn` works. Same checks and messages as the file.
void apply_override(const std::string& assignment, Config& cfg);

// Checks the config through the C ABI (dener_world_config_validate). Throws UsageError with the
// library's message, which names the offending field; `origin` says where the config came from.
void validate_config(const Config& cfg, const std::string& origin);

// A field's value for display and JSON: integers, the seed, reals, enum names, arrays.
using FieldValue = std::variant<int64_t, uint64_t, double, std::string, std::vector<double>>;

// Calls fn(key, value) for every [world] key, in dener_world_config order.
void for_each_world_field(const dener_world_config& cfg,
                          const std::function<void(std::string_view key, const FieldValue& value)>& fn);

// The name of an enum value of a [world] key ("knn" for protocol 2); "?" if unknown.
std::string world_enum_name(std::string_view key, int32_t value);

// Every qualified key a config file accepts ("world.n_pursuers", ...).
std::vector<std::string> known_keys();

}  // namespace dener_cli
