// Evaluation of exported actors, the paper's Table II measure (DESIGN.md, "Evaluation"):
// deterministic actors, fixed seeds, every agent acting on its own observation alone.
//
// Episode k starts from World::reset_seeded(seed + k) and runs episode_length steps. After every
// step (not after the reset) the pursuit statistics (learn::step_stats: the distance of each
// pursuer to its nearest evader, min / mean / max over pursuers, and the pursuer-evader contacts)
// and the network statistics (World::network_stats) are taken; an episode's row is their average
// over its steps (contacts: their sum). The summary is the mean and the population standard
// deviation over episodes (0 for fewer than 2) of every column, and the capture rate: the share
// of episodes with at least one contact.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "dener/core/config.hpp"
#include "dener/core/learn/policy.hpp"
#include "dener/core/world.hpp"

namespace dener::core::eval {

// One evaluation episode.
struct EpisodeResult {
  double dist_min = 0.0;     // per step: the nearest pursuer's distance to its evader (metres),
  double dist_mean = 0.0;    // the mean over pursuers and the farthest pursuer's; each averaged
  double dist_max = 0.0;     // over the episode's steps
  double captures = 0.0;     // pursuer-evader contacts summed over the steps
  double mean_degree = 0.0;  // network statistics averaged over the steps
  double reach_share = 0.0;
};

// Mean and standard deviation (population form) over episodes.
struct Stat {
  double mean = 0.0;
  double std = 0.0;
};

struct Summary {
  Stat dist_min, dist_mean, dist_max;
  double capture_rate = 0.0;  // share of episodes with at least one contact, in [0, 1]
  Stat captures, mean_degree, reach_share;
};

struct Report {
  int64_t episodes = 0;
  uint64_t seed = 0;
  int64_t steps_per_episode = 0;
  std::vector<EpisodeResult> rows;  // rows[k]: the episode from seed + k
  Summary summary;
  double seconds = 0.0;  // wall time of the evaluation (making the world included)
};

struct Options {
  int64_t episodes = 100;  // 1 .. kMaxEpisodes
  uint64_t seed = 12345;   // episode k from seed + k (wrapping modulo 2^64)
};

inline constexpr int64_t kMaxEpisodes = 100'000'000;

// Polled before episode k (k = 0 .. episodes-1, so `done` episodes have finished); returns true
// to stop. Stopping throws Error(Errc::state) and returns no partial report.
using StopRequest = std::function<bool(int64_t done, int64_t total)>;

// Throws Error(Errc::invalid_argument) naming the field when opt is out of range.
void validate(const Options& opt);

// Throws Error(Errc::invalid_argument) unless `world` gives every agent the observation the
// policy's actors were trained on: the same pursuers and evaders, the same observation mode and
// the same observation size per agent. The rest (arena, physics, protocol, sensing range,
// episode length, rewards) may differ.
void require_compatible(const learn::Policy& policy, const World& world);

// One episode of `policy` in `world` (compatible with it) from reset_seeded(seed).
EpisodeResult play_episode(learn::Policy& policy, World& world, uint64_t seed);

// The summary of a set of rows (all zeros for none).
Summary summarize(const std::vector<EpisodeResult>& rows);

// opt.episodes episodes of `policy` in a world made from `world` (validated, then checked with
// require_compatible). `stop` may be empty.
Report evaluate(learn::Policy& policy, const WorldConfig& world, const Options& opt, const StopRequest& stop = {});

// The same in the world config the policy was trained in.
Report evaluate(learn::Policy& policy, const Options& opt, const StopRequest& stop = {});

}  // namespace dener::core::eval
