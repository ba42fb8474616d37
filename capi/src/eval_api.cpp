// The C ABI of Table II evaluation (dener::core::eval): every argument is checked here, before
// any episode runs; then one call into core, and the results are copied out only on success.
#include <cstring>
#include <string>
#include <vector>

#include "convert.hpp"
#include "dener/core/eval/evaluate.hpp"
#include "dener/core/eval/report_json.hpp"
#include "guard.hpp"
#include "handles.hpp"
#include "records.hpp"

using dener::capi::guard;
using dener::capi::require_capacity;
using dener::capi::require_not_null;
namespace eval = dener::core::eval;

extern "C" {

DENER_API dener_status dener_eval_config_default(dener_eval_config* cfg, size_t struct_size) {
  return guard(__func__, [&] {
    dener::capi::write_default(cfg, struct_size, dener::capi::kEvalConfigV1Size, dener::capi::to_c(eval::Options{}));
  });
}

DENER_API dener_status dener_policy_evaluate(dener_policy* policy, const dener_world_config* world_cfg,
                                             const dener_eval_config* cfg, dener_eval_report* report,
                                             dener_eval_episode* episodes, size_t n_episodes,
                                             dener_eval_callback callback, void* user) {
  return guard(__func__, [&] {
    require_not_null(policy, "policy");
    const eval::Options opt = dener::capi::eval_from_c(cfg);
    const size_t report_size = dener::capi::output_size(report, dener::capi::kEvalReportV1Size, "report");
    if (episodes) require_capacity(n_episodes, static_cast<size_t>(opt.episodes), "episodes");
    const dener::core::WorldConfig world = world_cfg ? dener::capi::from_c(world_cfg) : policy->p.world_config();
    eval::StopRequest stop;
    if (callback) stop = [&](int64_t done, int64_t total) { return callback(done, total, user) != 0; };

    const eval::Report r = eval::evaluate(policy->p, world, opt, stop);
    dener::capi::write_sized(report, dener::capi::to_c(r), report_size);
    if (episodes)
      for (size_t k = 0; k < r.rows.size(); ++k) episodes[k] = dener::capi::to_c(r.rows[k]);
  });
}

DENER_API dener_status dener_eval_report_json(const char* policy_name, const dener_world_config* world_cfg,
                                              const dener_eval_report* report, const dener_eval_episode* episodes,
                                              size_t n_episodes, char* text, size_t capacity, size_t* length) {
  return guard(__func__, [&] {
    require_not_null(policy_name, "policy_name");
    const dener::core::WorldConfig world = dener::capi::from_c(world_cfg);
    const dener_eval_report r = dener::capi::read_sized(report, dener::capi::kEvalReportV1Size, dener_eval_report{}, "report");
    if (r.episodes < 1 || r.episodes > eval::kMaxEpisodes)
      dener::core::invalid("report->episodes = " + std::to_string(r.episodes) + " is outside [1, " +
                           std::to_string(eval::kMaxEpisodes) + "]");
    require_not_null(episodes, "episodes");
    require_capacity(n_episodes, static_cast<size_t>(r.episodes), "episodes");
    const std::string json = eval::report_json(dener::capi::report_from_c(r, episodes), world, policy_name);
    if (text) {
      require_capacity(capacity, json.size() + 1, "text");
      std::memcpy(text, json.c_str(), json.size() + 1);
    }
    if (length) *length = json.size();
  });
}

}  // extern "C"
