// eval.json: an evaluation report as JSON text, the one writer of that format (`dener eval`
// through dener_eval_report_json, the end of a run through dener_run_evaluate).
#pragma once

#include <string>

#include "dener/core/config.hpp"
#include "dener/core/eval/evaluate.hpp"

namespace dener::core::eval {

// The report (summary, per-episode rows, seconds) of an evaluation of `policy_name` in `world`,
// as an indented JSON object with a final newline: command, versions, policy, episodes, seed,
// steps_per_episode, seconds, world (every field), distance {min, ave, max} {mean, std},
// capture_rate, captures_per_episode, mean_degree, reach_share, per_episode (one array per
// column of EpisodeResult).
std::string report_json(const Report& report, const WorldConfig& world, const std::string& policy_name);

}  // namespace dener::core::eval
