// Table II evaluation: the episode loop, the per-episode averages and the summary over episodes.
// The arithmetic (sums in step order, then one multiplication by 1 / episode_length; means as a
// left fold over episodes divided by their count) is what `dener eval` has always printed, so
// its tables stay the same to the last bit.
#include "dener/core/eval/evaluate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "dener/core/error.hpp"
#include "dener/core/learn/trainer.hpp"  // learn::step_stats, the statistics training logs too

namespace dener::core::eval {
namespace {

using Column = double EpisodeResult::*;

double mean_of(const std::vector<EpisodeResult>& rows, Column c) {
  if (rows.empty()) return 0.0;
  double s = 0.0;
  for (const EpisodeResult& r : rows) s += r.*c;
  return s / static_cast<double>(rows.size());
}

// Population form; 0 for fewer than 2 episodes.
double std_of(const std::vector<EpisodeResult>& rows, Column c) {
  if (rows.size() < 2) return 0.0;
  const double m = mean_of(rows, c);
  double s = 0.0;
  for (const EpisodeResult& r : rows) s += (r.*c - m) * (r.*c - m);
  return std::sqrt(s / static_cast<double>(rows.size()));
}

Stat stat_of(const std::vector<EpisodeResult>& rows, Column c) { return {mean_of(rows, c), std_of(rows, c)}; }

std::string count_of(int32_t n, const char* noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

std::string agents_text(const WorldConfig& c) {
  return count_of(c.n_pursuers, "pursuer") + " and " + count_of(c.n_evaders, "evader");
}

}  // namespace

void validate(const Options& opt) {
  if (opt.episodes < 1 || opt.episodes > kMaxEpisodes)
    invalid("episodes = " + std::to_string(opt.episodes) + " is outside [1, " + std::to_string(kMaxEpisodes) + "]");
}

void require_compatible(const learn::Policy& policy, const World& world) {
  const WorldConfig& trained = policy.world_config();
  const WorldConfig& given = world.config();
  if (given.n_pursuers != trained.n_pursuers || given.n_evaders != trained.n_evaders)
    invalid("world_cfg has " + agents_text(given) + ", the policy has actors for " + agents_text(trained));
  if (given.obs_mode != trained.obs_mode)
    invalid("world_cfg's obs_mode differs from the policy's (its actors read another observation layout)");
  for (int32_t a = 0; a < world.n_agents(); ++a) {
    if (world.obs_dim(a) != policy.obs_dim(a))
      invalid("world_cfg gives agent " + std::to_string(a) + " an observation of " + std::to_string(world.obs_dim(a)) +
              " values, the policy's actor reads " + std::to_string(policy.obs_dim(a)) +
              " (n_obstacles, local_k_obstacles or local_k_agents differ)");
  }
}

EpisodeResult play_episode(learn::Policy& policy, World& world, uint64_t seed) {
  const int32_t na = world.n_agents(), stride = world.obs_stride();
  const int32_t steps = world.config().episode_length;
  std::vector<double> obs(static_cast<size_t>(na) * static_cast<size_t>(stride)), act(static_cast<size_t>(na) * 2);
  EpisodeResult r;
  world.reset_seeded(seed);
  for (int32_t t = 0; t < steps; ++t) {
    world.observe(obs.data(), stride);
    // Decentralised execution: agent a's actor sees row a of the observations and nothing else.
    for (int32_t a = 0; a < na; ++a)
      policy.act(a, obs.data() + static_cast<size_t>(a) * static_cast<size_t>(stride), act.data() + 2 * static_cast<size_t>(a));
    world.step(act.data());
    const learn::StepStats s = learn::step_stats(world);
    const NetworkStats n = world.network_stats();
    r.dist_min += s.dist_min;
    r.dist_mean += s.dist_mean;
    r.dist_max += s.dist_max;
    r.captures += static_cast<double>(s.captures);
    r.mean_degree += n.mean_degree;
    r.reach_share += n.reach_share;
  }
  const double inv_t = 1.0 / static_cast<double>(steps);
  r.dist_min *= inv_t;
  r.dist_mean *= inv_t;
  r.dist_max *= inv_t;
  r.mean_degree *= inv_t;
  r.reach_share *= inv_t;
  return r;
}

Summary summarize(const std::vector<EpisodeResult>& rows) {
  Summary s;
  s.dist_min = stat_of(rows, &EpisodeResult::dist_min);
  s.dist_mean = stat_of(rows, &EpisodeResult::dist_mean);
  s.dist_max = stat_of(rows, &EpisodeResult::dist_max);
  if (!rows.empty()) {
    const auto hit = std::count_if(rows.begin(), rows.end(), [](const EpisodeResult& r) { return r.captures > 0.0; });
    s.capture_rate = static_cast<double>(hit) / static_cast<double>(rows.size());
  }
  s.captures = stat_of(rows, &EpisodeResult::captures);
  s.mean_degree = stat_of(rows, &EpisodeResult::mean_degree);
  s.reach_share = stat_of(rows, &EpisodeResult::reach_share);
  return s;
}

Report evaluate(learn::Policy& policy, const WorldConfig& world_cfg, const Options& opt, const StopRequest& stop) {
  validate(opt);
  const auto start = std::chrono::steady_clock::now();
  World world(world_cfg);
  require_compatible(policy, world);
  Report r;
  r.episodes = opt.episodes;
  r.seed = opt.seed;
  r.steps_per_episode = world_cfg.episode_length;
  r.rows.reserve(static_cast<size_t>(opt.episodes));
  for (int64_t k = 0; k < opt.episodes; ++k) {
    if (stop && stop(k, opt.episodes))
      fail(Errc::state, "stopped by the callback before episode " + std::to_string(k) + " of " +
                            std::to_string(opt.episodes) + "; no report");
    r.rows.push_back(play_episode(policy, world, opt.seed + static_cast<uint64_t>(k)));
  }
  r.summary = summarize(r.rows);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

Report evaluate(learn::Policy& policy, const Options& opt, const StopRequest& stop) {
  return evaluate(policy, policy.world_config(), opt, stop);
}

}  // namespace dener::core::eval
