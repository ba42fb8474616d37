#include "records.hpp"

#include <algorithm>

#include "guard.hpp"

namespace dener::capi {

dener_episode_metrics to_c(const core::learn::EpisodeMetrics& m) {
  dener_episode_metrics o{};
  o.struct_size = sizeof(o);
  o.episode = m.episode;
  o.env_steps = m.env_steps;
  o.update_rounds = m.update_rounds;
  o.pursuer_reward = m.pursuer_reward;
  o.evader_reward = m.evader_reward;
  std::copy(m.pursuer_terms.begin(), m.pursuer_terms.end(), o.pursuer_terms);
  std::copy(m.evader_terms.begin(), m.evader_terms.end(), o.evader_terms);
  o.dist_min = m.dist_min;
  o.dist_mean = m.dist_mean;
  o.dist_max = m.dist_max;
  o.captures = m.captures;
  o.mean_degree = m.mean_degree;
  o.reach_share = m.reach_share;
  o.critic_loss = m.critic_loss;
  o.actor_loss = m.actor_loss;
  o.noise_std = m.noise_std;
  o.elapsed_seconds = m.elapsed_seconds;
  return o;
}

dener_eval_config to_c(const core::eval::Options& o) {
  dener_eval_config c{};
  c.struct_size = sizeof c;
  c.episodes = o.episodes;
  c.seed = o.seed;
  return c;
}

core::eval::Options eval_from_c(const dener_eval_config* user) {
  const dener_eval_config c = read_sized(user, kEvalConfigV1Size, to_c(core::eval::Options{}), "cfg");
  core::eval::Options o;
  o.episodes = c.episodes;
  o.seed = c.seed;
  core::eval::validate(o);
  return o;
}

dener_eval_report to_c(const core::eval::Report& r) {
  dener_eval_report c{};
  c.episodes = r.episodes;
  c.seed = r.seed;
  c.steps_per_episode = r.steps_per_episode;
  const core::eval::Summary& s = r.summary;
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

dener_eval_episode to_c(const core::eval::EpisodeResult& e) {
  return dener_eval_episode{e.dist_min, e.dist_mean, e.dist_max, e.captures, e.mean_degree, e.reach_share};
}

core::eval::Report report_from_c(const dener_eval_report& c, const dener_eval_episode* rows) {
  core::eval::Report r;
  r.episodes = c.episodes;
  r.seed = c.seed;
  r.steps_per_episode = c.steps_per_episode;
  r.seconds = c.seconds;
  core::eval::Summary& s = r.summary;
  s.dist_min = {c.dist_min_mean, c.dist_min_std};
  s.dist_mean = {c.dist_mean_mean, c.dist_mean_std};
  s.dist_max = {c.dist_max_mean, c.dist_max_std};
  s.capture_rate = c.capture_rate;
  s.captures = {c.captures_mean, c.captures_std};
  s.mean_degree = {c.mean_degree_mean, c.mean_degree_std};
  s.reach_share = {c.reach_share_mean, c.reach_share_std};
  r.rows.reserve(static_cast<size_t>(c.episodes));
  for (int64_t k = 0; k < c.episodes; ++k) {
    const dener_eval_episode& e = rows[k];
    r.rows.push_back({e.dist_min, e.dist_mean, e.dist_max, e.captures, e.mean_degree, e.reach_share});
  }
  return r;
}

}  // namespace dener::capi
