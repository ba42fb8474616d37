// The training loop: B worlds step in parallel, every vector step goes to the learner (the
// algorithm TrainerConfig::algorithm names, behind learner.hpp's seam), which updates when its
// schedule says; every finished episode reports its metrics.
//
// Same world config, trainer config and seed give bit-identical results whatever n_threads
// is: worlds draw from their own seed streams, and acting, storing and updating are serial.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dener/core/config.hpp"
#include "dener/core/learn/learner.hpp"
#include "dener/core/learn/trainer_config.hpp"
#include "dener/core/rng.hpp"
#include "dener/core/vecenv.hpp"

namespace dener::core::learn {

struct EpisodeMetrics {
  int64_t episode = 0;
  int64_t env_steps = 0;
  int64_t update_rounds = 0;
  double pursuer_reward = 0.0;
  double evader_reward = 0.0;
  std::array<double, kRewardTerms> pursuer_terms{};
  std::array<double, kRewardTerms> evader_terms{};
  double dist_min = 0.0, dist_mean = 0.0, dist_max = 0.0;
  double captures = 0.0;
  double mean_degree = 0.0, reach_share = 0.0;
  double critic_loss = 0.0, actor_loss = 0.0;
  double noise_std = 0.0;
  double elapsed_seconds = 0.0;
};

// Returns true to stop training after this episode.
using EpisodeCallback = std::function<bool(const EpisodeMetrics&)>;

// Asked by train() between vector steps and between update rounds, at most once every
// kStopPollSeconds: true asks training to stop (see Trainer::set_stop_poll).
using StopPoll = std::function<bool()>;
inline constexpr double kStopPollSeconds = 0.05;
// A stop that lands mid-episode finishes the episode if its end is estimated within
// kStopGraceSeconds (and is reached within twice that); otherwise the trainer pauses mid-episode.
inline constexpr double kStopGraceSeconds = 0.5;
struct StopTiming {
  double poll_seconds = kStopPollSeconds;
  double grace_seconds = kStopGraceSeconds;  // tests set 0: every mid-episode stop pauses
};

// Per-step distance statistics of one world, shared by training and evaluation.
struct StepStats {
  double dist_min = 0.0, dist_mean = 0.0, dist_max = 0.0;  // pursuers to their nearest evader
  int64_t captures = 0;                                      // pursuer-evader contacts
};
StepStats step_stats(const World& w);

// The critic's global state of a world: (px, py, vx, vy) per agent, then obstacle positions.
int32_t state_len(const WorldConfig& cfg);
void write_state(const World& w, double* out);

// Makes the learner for the worlds' layout: make_learner (cfg.algorithm) unless a caller, such
// as a test of the seam, brings its own.
using LearnerFactory = std::function<std::unique_ptr<Learner>(const AgentLayout&, const TrainerConfig&)>;

class Trainer {
 public:
  Trainer(const WorldConfig& world_cfg, const TrainerConfig& cfg, const LearnerFactory& make = make_learner);

  const WorldConfig& world_config() const { return world_cfg_; }
  const TrainerConfig& config() const { return cfg_; }
  const AgentLayout& layout() const { return layout_; }
  // The layout a trainer of these configs has, without making it (validates world_cfg).
  static AgentLayout layout_for(const WorldConfig& world_cfg, const TrainerConfig& cfg);

  // Runs whole episodes (all worlds finish together) until at least `episodes` more have
  // finished, or the callback asks to stop, or the stop poll does (stopped_by_poll()).
  void train(int64_t episodes, const EpisodeCallback& callback);

  // The stop poll of the train() calls to come (empty: none; the default). A stop it asks for
  // takes effect within about kStopGraceSeconds plus one update round: at the episode boundary
  // when that is near (kStopGraceSeconds), else at once, between two vector steps or two update
  // rounds, leaving the trainer paused mid-episode (mid_episode()). A paused trainer is whole in
  // memory: the next train() continues the episode exactly where it paused (the results are
  // those of an uninterrupted train()), but it cannot be checkpointed until the episode ends.
  // Without a stop request train() is unchanged, bit for bit.
  void set_stop_poll(StopPoll poll, StopTiming timing = {}) {
    stop_.poll = std::move(poll);
    stop_.timing = timing;
  }
  // The last train() returned because the stop poll asked (at a boundary or mid-episode).
  bool stopped_by_poll() const { return stop_.stopped; }
  // Between the start and the end of the worlds' episodes (a stop poll paused it there): the
  // state is not one a checkpoint can hold (checkpoints hold whole episodes).
  bool mid_episode() const { return steps_in_episode_[0] != 0 || tail_pending_; }
  // A train() stopped because an actor gave a non-finite action: its update rounds overflowed
  // into NaN/Inf parameters (training diverged). Such a trainer cannot be checkpointed.
  bool diverged() const { return diverged_; }

  // Actions for one world's observations [A][obs_stride] -> [A][2]. Errc::state, actions
  // unwritten, if an actor's action is NaN/Inf (its parameters overflowed: training diverged).
  void act(const double* obs, double* actions, bool explore);

  int64_t episodes() const { return episodes_; }
  int64_t env_steps() const { return env_steps_; }
  int64_t update_rounds() const { return learner_->progress().rounds; }

  // Where the wall time of this trainer's train() calls went (steady_clock seconds, summed
  // since the trainer was made; a checkpoint does not hold it, so a loaded trainer starts at
  // zero). The phases do not overlap, so their sum is at most the calls' wall time; the rest
  // (stop polls, the loop itself) is in none of them. act() outside train() is not counted.
  struct TimeProfile {
    double act = 0.0;      // the actors' forward pass for every world (Learner::act)
    double env = 0.0;      // the worlds' step, the critic's global state before and after it,
                           // and resetting the worlds whose episode ended
    double store = 0.0;    // handing the vector step's transitions to the learner (Learner::store)
    double update = 0.0;   // update rounds (Learner::update)
    double episode = 0.0;  // episode bookkeeping: each step's metrics summed per world, the
                           // finished episodes' metrics, and the episode callback's calls
  };
  const TimeProfile& time_profile() const { return time_; }

  Learner& learner() { return *learner_; }
  const Learner& learner() const { return *learner_; }
  VecEnv& env() { return env_; }
  const VecEnv& env() const { return env_; }

  // Everything a checkpoint holds beyond the learner's tensors and the worlds (the learner's
  // schedule counters and losses among them, as LearnerProgress).
  struct Counters {
    int64_t episodes = 0, env_steps = 0, since_update = 0, update_rounds = 0;
    uint64_t rng = 0, act_rng = 0;
    double critic_loss = 0.0, actor_loss = 0.0;
  };
  Counters counters() const;
  // The worlds' state and the learner's tensors are restored by the caller (checkpoint.cpp).
  void restore(const Counters& c);

 private:
  using Clock = std::chrono::steady_clock;
  enum class Tail { done, stopped, paused };
  Tail finish_step(const EpisodeCallback& callback, Clock::time_point start);
  // Adds the time since `mark` to `phase` and moves the mark to now: one clock read per phase.
  static void lap(double& phase, Clock::time_point& mark) {
    const Clock::time_point now = Clock::now();
    phase += std::chrono::duration<double>(now - mark).count();
    mark = now;
  }
  bool stop_now(bool at_boundary);
  void record_step();
  // After the actors acted into `actions` (worlds x agents x 2): Errc::state naming the agent
  // if one gave NaN/Inf; in training (`in_training`) that also marks the trainer diverged.
  void require_finite_actions(const std::vector<double>& actions, bool in_training);
  EpisodeMetrics finish_episode(int32_t world, double seconds);

  WorldConfig world_cfg_;
  TrainerConfig cfg_;
  VecEnv env_;
  AgentLayout layout_;
  std::unique_ptr<Learner> learner_;
  Rng rng_;      // training's draws: exploration, batch sampling, the learner's update
  Rng act_rng_;  // noise of act(explore = true), kept apart so that it does not shift training
  int64_t episodes_ = 0, env_steps_ = 0;
  int64_t batch_episode_ = 0;  // episodes_ when the episodes now running began (their exploration)
  bool tail_pending_ = false;  // paused between the update rounds of a step (finish_step resumes)
  bool diverged_ = false;      // see diverged()
  TimeProfile time_;           // see time_profile()

  // The stop poll and where a request stands (train() resets all but poll).
  struct StopState {
    StopPoll poll;
    StopTiming timing;
    Clock::time_point next_poll{}, requested_at{}, measured_from{};
    int64_t measured_steps = 0;  // steps_in_episode_[0] at measured_from
    bool requested = false, stopped = false;
  } stop_;

  // Step buffers, [W][A][...].
  std::vector<double> obs_, next_obs_, actions_, rewards_, terms_, state_, next_state_;
  std::vector<double> act_out_;  // act()'s actions, checked before the caller's buffer is written
  std::vector<uint8_t> done_, terminated_;  // terminated_ stays 0: episodes end by time limit
  // Per-world episode accumulators.
  std::vector<double> reward_sum_, term_sum_;  // [W][A], [W][A][T]
  std::vector<double> dist_min_, dist_mean_, dist_max_, captures_, degree_, reach_;
  std::vector<int64_t> steps_in_episode_;
};

}  // namespace dener::core::learn
