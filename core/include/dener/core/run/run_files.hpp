// The text files of a run directory besides metrics.csv: config.toml (the effective config,
// loadable by `dener train` and `dener sim`) and run.json (versions, start time, seeds, the
// config, the caller's note and one entry per resume). Both lay the configs out in the tables
// of the config files: [world] (WorldConfig), [train] (RunConfig's train keys, then
// TrainerConfig) and [eval] (RunConfig's eval_* fields; run_config.hpp's table_key).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dener/core/config.hpp"
#include "dener/core/learn/trainer_config.hpp"
#include "dener/core/run/run_config.hpp"

namespace dener::core::run {

struct Configs {
  WorldConfig world;
  learn::TrainerConfig trainer;
  RunConfig run;
};

// config.toml: `comment` lines (each after "# "), then every key of every table.
std::string config_toml(const Configs& cfg, const std::vector<std::string>& comment);

// The keys run.json's top level and a resume entry get from the library: a caller's note may
// not use them.
inline constexpr std::string_view kRunJsonKeys[] = {
    "dener_version", "abi_version", "run_dir", "start_time", "resumes", "seed", "episodes", "config", "restarted_from"};
inline constexpr std::string_view kResumeKeys[] = {"dener_version", "start_time", "from_episode"};

// Throws Error(invalid_argument) "<arg>: ..." unless `note` is empty or a JSON object none of
// whose keys is in `reserved`.
void check_note(const std::string& note, std::span<const std::string_view> reserved, const char* arg);

// One session of a run: its creation, or a resume.
struct Session {
  std::string dir;
  std::string start_time;    // UTC, 2024-01-31T12:00:00Z
  int64_t from_episode = 0;  // episodes when the session began
  std::string note;          // a JSON object (check_note) or ""
};

// run.json of a new run: versions, dir, start time, the note's keys, an empty "resumes", the
// seeds, the total episodes and the config. `previous`: the run.json of a run that stopped
// before its first checkpoint in the same directory and is restarted by this one; when it is a
// JSON object it is kept as "restarted_from" (its history: start time, note, resumes, config).
std::string new_run_json(const Session& s, const Configs& cfg, const std::string& previous = "");

// run.json after a resume: `existing` (its text; "" or text that is not a JSON object starts a
// new one) with a resume entry (version, start time, from_episode and the note's keys) and the
// seeds, episodes and config of now.
std::string resumed_run_json(const std::string& existing, const Session& s, const Configs& cfg);

// Errc::format naming `source` unless `text` is a JSON object (a run.json that is there but
// garbage is an error on resume, not replaced: Run::open).
void check_run_json(const std::string& text, const std::string& source);

// The run config a run.json records (keys it lacks keep their defaults). Throws Errc::format
// naming `source` when the text is not a run.json with a config.
RunConfig run_config_from_run_json(const std::string& text, const std::string& source);

// The world, trainer and run configs a run.json records (its "config" tables; keys it lacks keep
// their defaults), validated: what a run interrupted before its first checkpoint starts over
// with. Throws Errc::format naming `source` (and the key) when the text is not a run.json with
// a config, or a key is unknown or of the wrong type.
Configs configs_from_run_json(const std::string& text, const std::string& source);

// Now, as run.json writes it.
std::string utc_now();

}  // namespace dener::core::run
