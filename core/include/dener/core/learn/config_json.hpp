// World and trainer configs as JSON text (the __metadata__ of checkpoints and policy files, and
// run.json). Keys are the C ABI's field names (the config tables' rows); enums are written as
// their names, 64-bit seeds as decimal strings.
#pragma once

#include <string>

#include "dener/core/config.hpp"
#include "dener/core/learn/trainer_config.hpp"

namespace dener::core::learn {

std::string to_json(const WorldConfig& cfg);
std::string to_json(const TrainerConfig& cfg);

// A key the file lacks keeps its default, so files written before a field existed still load.
// A key this library does not know (a file from a newer dener), a wrong type or an unknown enum
// name throw Errc::format naming the key; `source` names the file in messages and `written_by`
// the dener version that wrote it ("" if unknown). The result is validated.
WorldConfig world_config_from_json(const std::string& text, const std::string& source,
                                   const std::string& written_by = "");
TrainerConfig trainer_config_from_json(const std::string& text, const std::string& source,
                                       const std::string& written_by = "");

}  // namespace dener::core::learn
