// The learner seam: what the training loop (trainer.hpp), checkpoints (checkpoint.hpp) and the
// C ABI need from a multi-agent learning algorithm, and nothing more. The Trainer steps W
// worlds, keeps the episode metrics, the RNG streams and the worlds' state; the Learner owns its
// networks, its optimisers, its storage (replay ring or rollout) and its update schedule.
//
// One vector step of training, as Trainer::train drives it:
//   act(obs, W, ActMode::rollout, episode, rng, actions)   actions of every agent of every world
//   env.step(actions)                                       rewards, next obs, episode ends
//   store({obs, actions, rewards, next_obs, state, next_state, terminated, truncated})
//   while (update_ready()) update(rng)
// then the worlds whose episode ended are reset and the next step's obs are the reset ones.
// Act and store are called once per vector step, in that order, with the same W.
//
// MADDPG (maddpg/maddpg_learner.hpp) keeps every transition in a replay ring; update_ready is
// true once per update_every stored transitions once learning_starts are stored, and update
// samples a batch from the ring.
//
// MAPPO (mappo/mappo_learner.hpp) implements it without a replay ring:
//   act(rollout): samples z ~ N(mu(o), sigma) per agent, u = tanh(z), and keeps, at the
//     rollout's row t for every world, o, z and log pi(u|o) (with the tanh correction). explore
//     samples without keeping anything; deterministic returns tanh(mu(o)), what Policy::act
//     computes from the exported mean network. noise_std reports the policy's mean sigma.
//   store: writes the value input (the global state when needs_state(), else the concatenated
//     obs), V(s) and V(s') of the step (s' the final observation of an ended episode, before
//     the reset), the rewards and the done flags at row t of its rollout [T][W] and advances t;
//     GAE bootstraps a truncated world from V(s'), a terminated one not at all, and the
//     rollout's last row from its V(s').
//   update_ready: t == T (the rollout is full) until its epochs are done; one update() is one
//     epoch: the first computes GAE(gamma, lambda) backwards over the T rows, each then shuffles
//     with the rng it is given and runs minibatches of the clipped surrogate and value losses;
//     the last clears the rollout (t = 0). progress(): since_update = t * W, rounds (epochs),
//     the mean losses of the last epoch.
//   save / load: networks, Adam moments, value normalisers, and with include_storage the
//     rollout rows 0 .. t, its cursor and, between epochs, the advantages (tensors
//     "rollout.*"), so that a resumed run is bit-identical; without them the rollout restarts
//     at t = 0. save_actors / actor_units: the mean networks, as the policy file's
//     "actor.<u>.*" tensors with "units" metadata, for Policy to load.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dener/core/learn/tensor_io.hpp"
#include "dener/core/learn/trainer_config.hpp"
#include "dener/core/rng.hpp"
#include "dener/core/thread_pool.hpp"

namespace dener::core::learn {

// What a learner needs to know of the world's layout.
struct AgentLayout {
  int32_t n_agents = 0;
  int32_t n_pursuers = 0;
  int32_t obs_stride = 0;
  std::vector<int32_t> obs_dim;  // per agent
  int32_t state_len = 0;         // critic base: 4A + 2M (state) or A * obs_stride (obs)
  int32_t episode_length = 0;    // steps per episode (sizes storage kept per episode)
};

// One actor network of an exported policy and the agents that use it (the policy file's
// "units" metadata, checkpoint.hpp): layer sizes from obs_dim to 2.
struct ActorUnit {
  std::vector<int32_t> agents;
  int32_t obs_dim = 0;
  std::vector<int32_t> sizes;
};

enum class ActMode {
  deterministic,  // the actors' own actions (evaluation, deployment)
  explore,        // with exploration; the learner keeps nothing (Trainer::act(explore = true))
  rollout,        // as explore, for the training step whose store() follows: the learner may
                  // keep what it needs of this call (log-probabilities, value estimates)
};

// One vector step of W worlds, after the environment stepped. Arrays are row-major per world:
// obs and next_obs [W][A][obs_stride], actions [W][A][2], rewards [W][A], state and next_state
// [W][4A + 2M] (trainer.hpp's write_state; null unless needs_state()), terminated and truncated
// [W] (0 or 1).
struct VecTransition {
  int32_t n_worlds = 0;
  const double* obs = nullptr;         // the observations act() was given
  const double* actions = nullptr;     // the actions act() returned
  const double* rewards = nullptr;
  const double* next_obs = nullptr;    // after the step; a finished episode's final observation
  const double* state = nullptr;       // global state before the step
  const double* next_state = nullptr;  // and after it
  const uint8_t* terminated = nullptr; // a terminal state: no value beyond next_obs
  const uint8_t* truncated = nullptr;  // the episode was cut (time limit): next_obs has a value
};

struct Losses {
  double critic = 0.0;  // value side (MADDPG: mean TD loss over units)
  double actor = 0.0;   // policy side (MADDPG: mean actor loss of the last actor update)
};

// The learner's counters, kept by the Trainer's checkpoint tensors ("trainer.counters",
// "trainer.losses"), which predate the seam.
struct LearnerProgress {
  int64_t since_update = 0;  // transitions stored towards the next update round
  int64_t rounds = 0;        // update rounds done
  Losses losses;             // of the latest round (0 before the first)
};

class Learner {
 public:
  virtual ~Learner() = default;

  // Actions for n_worlds worlds, obs [W][A][obs_stride] -> actions [W][A][2] in [-1, 1].
  // `episode` is the episode count that exploration schedules follow; random draws come from
  // rng (the Trainer's stream: training's for rollout, a separate one for explore).
  virtual void act(const double* obs, int32_t n_worlds, ActMode mode, int64_t episode, Rng& rng,
                   double* actions) = 0;
  // The exploration noise act() uses at `episode`, reported in the episode metrics.
  virtual double noise_std(int64_t episode) const = 0;

  // Whether store() needs the global state (the Trainer only computes it then).
  virtual bool needs_state() const = 0;
  // Keeps one vector step (see VecTransition); copies what it needs, keeps no pointer.
  virtual void store(const VecTransition& step) = 0;
  // True while an update round is due; each true answer is followed by one update().
  virtual bool update_ready() const = 0;
  // One update round; rng is the Trainer's training stream. pool holds the Trainer's threads
  // (the worlds' steps use them too, never at the same time); a learner may spread the round
  // over them, but its results must not depend on pool.size().
  virtual void update(Rng& rng, ThreadPool& pool) = 0;

  virtual LearnerProgress progress() const = 0;
  // From a checkpoint: Errc::format (the caller adds the file's name), changing nothing, for
  // progress its schedule cannot have made (MADDPG: since_update outside [0, update_every)).
  virtual void restore_progress(const LearnerProgress& p) = 0;

  // Checkpoint: networks, optimiser state and, with include_storage, the stored transitions.
  // load reads what save wrote (the storage only if the file has it; it starts empty
  // otherwise) into a learner made from the same layout and config. Errc::format on mismatch.
  virtual void save(TensorWriter& w, bool include_storage) const = 0;
  virtual void load(const TensorReader& r) = 0;

  // Storage as numbered records, for a run's checkpoints, which append only the records
  // stored since the previous checkpoint to their log (storage_log.hpp) instead of rewriting a
  // million-row replay ring every time. A learner that keeps little (a rollout) says false and
  // its storage goes into the checkpoint file (save with include_storage).
  //   storage_rows: the rows kept, numbered in the order stored: [first, end).
  //   write_storage_records: the records of rows [from, end) in order, to sink.
  //   save_storage_tail: what goes with a log into the checkpoint file (the learner's cursor
  //     and anything not in records); load() reads it back after read_storage_records.
  //   read_storage_records: restores rows from records (as written), appended after those
  //     restored so far; the first call on an empty learner numbers its first row first_row.
  //     Returns the rows read; Errc::format (naming source) for records that do not parse.
  using RecordSink = std::function<void(std::span<const float>)>;
  virtual bool storage_as_records() const { return false; }
  struct StorageRows {
    int64_t first = 0, end = 0;
  };
  virtual StorageRows storage_rows() const { return {}; }
  virtual void write_storage_records(int64_t /*from*/, const RecordSink& /*sink*/) const {}
  virtual void save_storage_tail(TensorWriter& /*w*/) const {}
  virtual int64_t read_storage_records(std::span<const float> /*records*/, int64_t /*first_row*/,
                                       const std::string& /*source*/) {
    return 0;
  }

  // Policy file: the actors as "actor.<u>.w<l>" / "actor.<u>.b<l>", unit u of actor_units().
  virtual void save_actors(TensorWriter& w) const = 0;
  virtual std::vector<ActorUnit> actor_units() const = 0;
};

// The learner cfg.algorithm names, for worlds of this layout, initialised from cfg.seed.
std::unique_ptr<Learner> make_learner(const AgentLayout& layout, const TrainerConfig& cfg);

// A tensor a learner's save writes: its name, dtype and shape.
struct TensorSpec {
  std::string name;
  Dtype dtype;
  TensorShape shape;
};
// Appends the specs of an MLP of these layer sizes (input first) as TensorWriter::add_mlp names
// and shapes them: "<prefix>.w<l>" F32 [out, in] and "<prefix>.b<l>" F32 [out] per layer.
void add_mlp_specs(std::vector<TensorSpec>& out, const std::string& prefix, const std::vector<int32_t>& sizes);
// The tensors make_learner(layout, cfg)'s save(w, false) writes, computed without making the
// learner: a checkpoint's loader checks the file against them before it allocates the learner
// whose size the file's configs declare (so that a small file cannot ask for gigabytes).
std::vector<TensorSpec> learner_tensors(const AgentLayout& layout, const TrainerConfig& cfg);

}  // namespace dener::core::learn
