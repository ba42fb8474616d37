// The C ABI of Table II evaluation (dener::core::eval): every argument is checked here, before
// any episode runs; then one call into core, and the results are copied out only on success.
#include <string>
#include <vector>

#include "convert.hpp"
#include "dener/core/eval/evaluate.hpp"
#include "guard.hpp"
#include "handles.hpp"

using dener::capi::guard;
using dener::capi::require_capacity;
using dener::capi::require_not_null;
namespace eval = dener::core::eval;

namespace {

constexpr size_t kEvalConfigV1Size = sizeof(dener_eval_config);
constexpr size_t kEvalReportV1Size = sizeof(dener_eval_report);

dener_eval_config to_c(const eval::Options& o) {
  dener_eval_config c{};
  c.struct_size = sizeof c;
  c.episodes = o.episodes;
  c.seed = o.seed;
  return c;
}

eval::Options from_c(const dener_eval_config* user) {
  const dener_eval_config c = dener::capi::read_sized(user, kEvalConfigV1Size, to_c(eval::Options{}), "cfg");
  eval::Options o;
  o.episodes = c.episodes;
  o.seed = c.seed;
  eval::validate(o);
  return o;
}

dener_eval_report to_c(const eval::Report& r) {
  dener_eval_report c{};
  c.episodes = r.episodes;
  c.seed = r.seed;
  c.steps_per_episode = r.steps_per_episode;
  const eval::Summary& s = r.summary;
  c.dist_min_mean = s.dist_min.mean;
  c.dist_min_std = s.dist_min.std;
  c.dist_mean_mean = s.dist_mean.mean;
  c.dist_mean_std = s.dist_mean.std;
  c.dist_max_mean = s.dist_max.mean;
  c.dist_max_std = s.dist_max.std;
  c.capture_rate = s.capture_rate;
  c.captures_mean = s.captures.mean;
  c.captures_std = s.captures.std;
  c.mean_degree_mean = s.mean_degree.mean;
  c.mean_degree_std = s.mean_degree.std;
  c.reach_share_mean = s.reach_share.mean;
  c.reach_share_std = s.reach_share.std;
  c.seconds = r.seconds;
  return c;
}

dener_eval_episode to_c(const eval::EpisodeResult& e) {
  return dener_eval_episode{e.dist_min, e.dist_mean, e.dist_max, e.captures, e.mean_degree, e.reach_share};
}

}  // namespace

extern "C" {

DENER_API dener_status dener_eval_config_default(dener_eval_config* cfg, size_t struct_size) {
  return guard(__func__, [&] {
    dener::capi::write_default(cfg, struct_size, kEvalConfigV1Size, to_c(eval::Options{}));
  });
}

DENER_API dener_status dener_policy_evaluate(dener_policy* policy, const dener_world_config* world_cfg,
                                             const dener_eval_config* cfg, dener_eval_report* report,
                                             dener_eval_episode* episodes, size_t n_episodes,
                                             dener_eval_callback callback, void* user) {
  return guard(__func__, [&] {
    require_not_null(policy, "policy");
    const eval::Options opt = from_c(cfg);
    const size_t report_size = dener::capi::output_size(report, kEvalReportV1Size, "report");
    if (episodes) require_capacity(n_episodes, static_cast<size_t>(opt.episodes), "episodes");
    const dener::core::WorldConfig world = world_cfg ? dener::capi::from_c(world_cfg) : policy->p.world_config();
    eval::StopRequest stop;
    if (callback) stop = [&](int64_t done, int64_t total) { return callback(done, total, user) != 0; };

    const eval::Report r = eval::evaluate(policy->p, world, opt, stop);
    dener::capi::write_sized(report, to_c(r), report_size);
    if (episodes)
      for (size_t k = 0; k < r.rows.size(); ++k) episodes[k] = to_c(r.rows[k]);
  });
}

}  // extern "C"
