// MADDPG behind the learner seam (learner.hpp): the networks (maddpg.hpp), a replay ring
// (replay.hpp) that every world's transitions go into, and openai/maddpg's schedule: one update
// round per update_every stored transitions, none before learning_starts are stored, each on a
// batch of batch_size rows sampled with replacement.
//
// Exploration: Gaussian noise of std cfg.noise_std(episode) on tanh(mu(o)), clipped to [-1, 1].
// Every random draw (noise, batch indices, TD3 target smoothing) comes from the rng the Trainer
// passes, in the order openai/maddpg-style code makes them, so a run is reproducible bit for bit.
//
// Checkpoint tensors, per unit u (and critic c): "actor.<u>", "actor_target.<u>",
// "adam.actor.<u>.{m,v,t}", "critic.<u>.<c>", "critic_target.<u>.<c>", "adam.critic.<u>.<c>.{m,v,t}"
// (MLPs as TensorWriter::add_mlp), and with the storage "replay.cursor" (size, next) and
// "replay.{obs,next_obs,act,rew,state,next_state,done}" (F32, the stored rows in slot order).
// A run's checkpoints keep the rows in their log instead (storage_log.hpp; records as
// ReplayBuffer::write_records) and the file holds "replay.log_rows" (oldest kept, rows stored)
// and "replay.pending_obs" / "replay.pending_state" (the newest rows' successors).
#pragma once

#include <cstdint>
#include <vector>

#include "dener/core/learn/learner.hpp"
#include "dener/core/learn/maddpg/maddpg.hpp"
#include "dener/core/learn/maddpg/replay.hpp"

namespace dener::core::learn::maddpg {

class MaddpgLearner final : public Learner {
 public:
  // Networks initialised from the stream derive_seed(cfg.seed, 1).
  MaddpgLearner(const AgentLayout& layout, const TrainerConfig& cfg);

  void act(const double* obs, int32_t n_worlds, ActMode mode, int64_t episode, Rng& rng,
           double* actions) override;
  double noise_std(int64_t episode) const override { return cfg_.noise_std(episode); }

  bool needs_state() const override { return cfg_.critic_input == CriticInput::state; }
  void store(const VecTransition& step) override;
  bool update_ready() const override { return since_update_ >= cfg_.update_every; }
  void update(Rng& rng, ThreadPool& pool) override;

  LearnerProgress progress() const override;
  void restore_progress(const LearnerProgress& p) override;

  // What save(w, false) writes for this layout and config (learner.hpp's learner_tensors).
  static std::vector<TensorSpec> tensors(const AgentLayout& layout, const TrainerConfig& cfg);

  void save(TensorWriter& w, bool include_storage) const override;
  void load(const TensorReader& r) override;
  bool storage_as_records() const override { return true; }
  StorageRows storage_rows() const override { return {replay_.oldest_row(), replay_.rows_added()}; }
  void write_storage_records(int64_t from, const RecordSink& sink) const override { replay_.write_records(from, sink); }
  void save_storage_tail(TensorWriter& w) const override;
  int64_t read_storage_records(std::span<const float> records, int64_t first_row, const std::string& source) override {
    return replay_.read_records(records, first_row, source);
  }
  void save_actors(TensorWriter& w) const override;
  std::vector<ActorUnit> actor_units() const override;

  // For tests and benchmarks that look inside.
  Maddpg& maddpg() { return maddpg_; }
  const Maddpg& maddpg() const { return maddpg_; }
  ReplayBuffer& replay() { return replay_; }
  const ReplayBuffer& replay() const { return replay_; }

 private:
  void save_replay(TensorWriter& w) const;
  void load_replay(const TensorReader& r);
  void load_storage_tail(const TensorReader& r);

  TrainerConfig cfg_;
  Maddpg maddpg_;
  ReplayBuffer replay_;
  int64_t since_update_ = 0;  // stored transitions not yet paid for by an update round
  std::vector<int64_t> batch_;
  std::vector<uint8_t> ended_;  // store(): per world, reset after this step
};

}  // namespace dener::core::learn::maddpg
