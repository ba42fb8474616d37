// TOML experiment files for the dener program: the mapping from TOML keys to the C ABI's
// config structs, built from the library's reflection of its config tables, so the file loader,
// `--set`, the error messages and the config.toml a run writes (the library writes it from the
// same tables) agree.
//
// Sections (top-level tables):
//   [world]  the fields of dener_world_config (enums as strings: obs_mode = "local", ...)
//   [train]  the fields of dener_run_config that are not eval_* (episodes: the run's total,
//            checkpoint_every), then those of dener_trainer_config (critic_input = "state" |
//            "obs"; share_pursuers and twin_critics are booleans)
//   [eval]   dener_run_config's eval_* fields without the prefix: the evaluation after training
//            and the defaults of `dener eval`: episodes (0 skips the evaluation after training)
//            and seed
// Unknown tables, unknown keys, wrong types and bad enum strings are errors naming the key.
#pragma once

#include <dener/dener.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace dener_cli {

// Everything a config file can set. Keys absent from the file keep the defaults.
struct Config {
  dener_world_config world;
  dener_trainer_config trainer;
  dener_run_config run;
};

// The library's defaults (dener_*_config_default).
Config default_config();

// Reads a TOML file over cfg. Throws UsageError ("config: FILE:LINE:COL: ...") naming the
// offending key or table; cfg may be partly updated when it throws.
void load_config_file(const std::string& path, Config& cfg);

// Applies one "table.key=value" override (`--set world.n_pursuers=10`). The value is read as
// a TOML value (10, 0.5, "knn", [1.0, 0.7, 0.4], true); a value that is not valid TOML is taken
// as a bare string, so `--set world.protocol=knn` works. Same checks and messages as the file.
void apply_override(const std::string& assignment, Config& cfg);

// Checks the config through the C ABI (dener_world_config_validate, _trainer_, _run_). Throws
// UsageError naming the offending key; `origin` says where the config came from.
void validate_config(const Config& cfg, const std::string& origin);

// A library message about a config field ("... world config: n_pursuers = 0 ...", "... trainer
// config: batch_size = 0 ...", "... run config: eval_episodes = -1 ...") as the CLI's message
// naming the key ("config: ORIGIN: invalid value of key 'eval.episodes': episodes = -1 ...");
// nullopt if the message names no known field.
std::optional<std::string> config_error_from_library(const std::string& library_msg, const std::string& origin);

// A field's value for messages: integers, the seed, reals, enum names, arrays, booleans.
using FieldValue = std::variant<int64_t, uint64_t, double, std::string, std::vector<double>, bool>;

// Calls fn(key, value) for every [world] key, in dener_world_config order.
void for_each_world_field(const dener_world_config& cfg,
                          const std::function<void(std::string_view key, const FieldValue& value)>& fn);

// The name of an enum value of a [world] key ("knn" for protocol 2); "?" if unknown.
std::string world_enum_name(std::string_view key, int32_t value);

// Every qualified key a config file accepts ("world.n_pursuers", ...).
std::vector<std::string> known_keys();

// The first key of dener_world_config or dener_trainer_config (the configs a resumed run keeps
// from its checkpoint) whose value differs between a and b, as "train.batch_size = 64 (the
// checkpoint has 1024)", where `b_name` names b; "" when they agree.
std::string first_library_difference(const Config& a, const Config& b, const std::string& b_name);

// A value as TOML text (1.5, 3, "knn", [1.0, 0.7, 0.4], true).
std::string toml_text(const FieldValue& v);

}  // namespace dener_cli
