// One arena of the MPE simple_tag world, generalised to N pursuers, E evaders, M obstacles.
//
// Physics is openai/multiagent-particle-envs core.py, exactly (double precision):
//   F_i = accel_i u_i + sum over colliding pairs of contact forces (from the step's start),
//   v <- v (1 - damping) + F/m dt, |v| clamped to max_speed, p <- p + v dt.
// With integration = mpe2 the order is MPE2's (and PettingZoo 1.25 mpe's) integrate_state:
//   p <- p + v dt with the velocity the step starts from, then the same velocity update.
// The softplus contact force never reaches zero; pairs whose gap exceeds 50 contact_margin are
// skipped: their force is below contact_force * margin * e^-50 (< 1e-22 at the defaults).
#pragma once

#include <cstdint>
#include <vector>

#include "dener/core/config.hpp"
#include "dener/core/grid.hpp"
#include "dener/core/network.hpp"
#include "dener/core/rng.hpp"
#include "dener/core/vec2.hpp"

namespace dener::core {

inline constexpr int32_t kRewardTerms = 5;  // bound, collision, capture, distance, network
enum RewardTerm : int32_t { kTermBound = 0, kTermCollision, kTermCapture, kTermDistance, kTermNetwork };

class World {
 public:
  // Validates cfg (throws dener::Error) and resets: episode 0 from cfg.seed.
  explicit World(const WorldConfig& cfg);

  const WorldConfig& config() const { return cfg_; }
  int32_t n_agents() const { return n_agents_; }
  int32_t n_pursuers() const { return cfg_.n_pursuers; }
  int32_t n_evaders() const { return cfg_.n_evaders; }
  int32_t n_obstacles() const { return cfg_.n_obstacles; }
  bool is_evader(int32_t agent) const { return agent >= cfg_.n_pursuers; }

  void reset();                      // next episode from the world's seed stream
  void reset_seeded(uint64_t seed);  // restart the stream at seed, then reset
  uint64_t rng_state() const { return rng_.state(); }
  // Counters restored from outside (restore_counters) stay below this, 2^53, so that stepping on
  // can never overflow them (2^53 steps are 285 years at a million steps a second).
  static constexpr int64_t kMaxCounter = int64_t{1} << 53;
  // Restores the counters and seed stream saved with a checkpoint (state via set_state).
  void restore_counters(int64_t steps, int64_t episode, uint64_t rng_state) {
    steps_ = steps;
    episode_ = episode;
    rng_.set_state(rng_state);
  }

  // u: [n_agents][2], every value finite (throws dener::Error invalid_argument otherwise,
  // changing nothing). An action so large that the step would overflow a velocity or a
  // position (the config's bounds keep every |u| up to about 1e290 finite) throws
  // Error(state) naming the agent, and the world stays as it was before the call.
  void step(const double* u);

  int64_t steps() const { return steps_; }
  int64_t episode() const { return episode_; }

  int32_t obs_dim(int32_t agent) const;
  int32_t obs_stride() const;
  // Rows of `stride` doubles (>= obs_stride()), zero-padded.
  void observe(double* out, int32_t stride) const;
  void observe_agent(int32_t agent, double* out) const;

  const std::vector<double>& rewards() const { return rewards_; }  // [n_agents]
  const std::vector<double>& terms() const { return terms_; }      // [n_agents][kRewardTerms]

  const std::vector<Vec2>& positions() const { return pos_; }
  const std::vector<Vec2>& velocities() const { return vel_; }
  const std::vector<Vec2>& obstacles() const { return obstacles_; }

  // Any pointer may be null to keep that part; values must be finite (checked before any
  // change). Rewards become zero; the network is rebuilt on the next query.
  void set_state(const Vec2* pos, const Vec2* vel, const Vec2* obstacles);

  // The configured network on the current positions (built on demand, cached until the
  // positions change).
  const Network& network() const;
  NetworkStats network_stats() const;

  // Up to this many entities (agents + obstacles) contacts, collisions and local observations
  // use all-pairs loops, above it a uniform grid; both give the same results. For tests and
  // benchmarks of the two paths; the default suits small and large worlds alike.
  void set_brute_force_limit(int32_t entities) { brute_force_limit_ = entities; }

  double radius(int32_t agent) const { return is_evader(agent) ? cfg_.evader_radius : cfg_.pursuer_radius; }

  // One agent's motion in one step under the total force on it: damping, force / mass, the
  // speed cap, then the position, or the position first under Integration::mpe2 (the header's
  // formulas, as cfg.integration says). World::step runs it for every agent;
  // the deployment's prediction runs the same function, so that its steps match World::step
  // when no contact force acts (to an ulp or so: the compiler may contract the two call sites'
  // arithmetic into FMAs differently).
  static void integrate_agent(const WorldConfig& cfg, bool evader, Vec2 force, Vec2& pos, Vec2& vel);

 private:
  void apply_contact_forces();
  void integrate();  // into next_pos_ / next_vel_; throws Error(state) if they are not finite
  void check_next_state() const;
  void compute_rewards();
  void compute_rewards_mpe();
  void compute_rewards_dener();
  void observe_mpe(int32_t agent, double* out) const;
  void observe_local(int32_t agent, double* out) const;
  struct ObsSlots;  // world.cpp: the nearest obstacles / pursuers and the target of one agent
  void observe_local_grid(int32_t agent, ObsSlots& slots) const;
  void observe_local_group(const int32_t* agents, ObsSlots* const* slots) const;
  void observe_local_all(double* out, int32_t stride) const;
  void write_local(int32_t agent, const ObsSlots& slots, double* out) const;
  void clear_rewards();
  bool use_grid() const;

  WorldConfig cfg_;
  int32_t n_agents_;
  Rng rng_;
  int64_t steps_ = 0;
  int64_t episode_ = -1;
  int32_t brute_force_limit_;

  std::vector<Vec2> pos_, vel_, obstacles_;
  std::vector<Vec2> force_;
  // The step integrates into these and swaps them in only once the new state is known to be
  // finite, so a failed step leaves pos_ and vel_ as they were.
  std::vector<Vec2> next_pos_, next_vel_;
  std::vector<double> rewards_, terms_;

  // Scratch, reused every step so that the hot path does not allocate.
  std::vector<Vec2> entities_;  // agents then obstacles, for the contact grid
  SpatialGrid contact_grid_;
  mutable SpatialGrid agent_grid_, obstacle_grid_;  // for rewards and local observations
  mutable bool grids_valid_ = false;
  mutable Network network_;
  mutable NetworkScratch net_scratch_;
  mutable bool network_valid_ = false;
  std::vector<double> r_np_;
  std::vector<int32_t> contacts_;  // per-agent pursuer-evader contacts of the last step
  std::vector<int32_t> overlaps_;  // per-agent overlaps with teammates and obstacles (scratch)

  void ensure_grids() const;
  void invalidate_caches() {
    grids_valid_ = false;
    network_valid_ = false;
  }
};

}  // namespace dener::core
