// World and trainer configs as JSON text (the __metadata__ of checkpoints and policy files, and
// run.json). Keys are the C ABI's field names; enums are written as their names.
#pragma once

#include <string>

#include "dener/core/config.hpp"
#include "dener/core/learn/trainer_config.hpp"

namespace dener::core::learn {

std::string to_json(const WorldConfig& cfg);
std::string to_json(const TrainerConfig& cfg);

// Throw Errc::format naming the key on a missing key, a wrong type or an unknown enum name;
// `source` names the file in messages. The result is validated.
WorldConfig world_config_from_json(const std::string& text, const std::string& source);
TrainerConfig trainer_config_from_json(const std::string& text, const std::string& source);

}  // namespace dener::core::learn
