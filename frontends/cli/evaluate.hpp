// Evaluation of a trained policy, the paper's Table II measure: shared by `dener eval` and the
// evaluation at the end of `dener train`.
#pragma once

#include <dener/dener.hpp>

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>

#include "config_file.hpp"

namespace dener_cli {

struct EvalReport {
  std::string policy_path;
  dener::WorldConfig world;  // the world evaluated in: the policy's
  // dener_policy_evaluate's summary (episodes, seed, steps per episode, means and standard
  // deviations over episodes, capture rate) and its per-episode rows: distance of the pursuers
  // to the nearest evader, min / mean / max over pursuers per step, averaged over the episode's
  // steps; pursuer-evader contacts summed over steps; network statistics averaged over steps.
  // After training the rows are the run's eval.json's (dener_run_evaluate), not kept here.
  dener::EvalReport result;
  double seconds = 0.0;  // loading the policy and evaluating it
};

// Loads the policy (or a checkpoint's actors) and evaluates it with dener_policy_evaluate in
// its own world config: episode k from dener_world_reset_seeded(seed + k), every agent acting
// with its deterministic actor on its own observation (decentralised execution).
// `interrupted` (may be empty) is polled once per episode; when it returns true, evaluation
// stops and RuntimeError("evaluation interrupted") is thrown. A policy that does not load is
// "cannot load the policy '<path>': ..." (policy_file.hpp).
EvalReport evaluate_policy(const std::string& policy_path, int64_t episodes, uint64_t seed,
                           const std::function<bool()>& interrupted = {});

// The run config of the run a path names (its [eval] settings: eval_episodes, eval_seed): its
// config.toml when the path is a run directory with one (a config that no longer loads is a
// warning, and the defaults are used), else the defaults.
dener_run_config run_eval_settings(const std::string& path);

// The Table II summary: Min / Ave / Max distance, capture rate, captures per episode, network.
void print_eval_table(std::ostream& out, const EvalReport& r);

// eval.json's text (dener::eval_report_json, the library's writer of every eval.json): the
// settings, the means (and standard deviations), the per-episode arrays; seconds is r.seconds.
std::string eval_json_text(const EvalReport& r);

}  // namespace dener_cli
