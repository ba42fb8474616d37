// MAPPO (Yu et al. 2022) behind the learner seam (learner.hpp): on-policy PPO with centralised
// value networks, for the pursuers and the learning evader at once.
//
// Units: with ppo_share (MAPPO's parameter sharing, the default) one actor and one value
// network per team (the pursuers; the evaders), else one per agent. An actor is an MLP
// (`layers` x `hidden` ReLU, as MADDPG's) from the agent's observation to the means mu of a
// 2-d Gaussian on the pre-tanh action z, with a learned state-independent log-std per unit;
// u = tanh(z). Its last layer starts at 0.01 x Glorot (MAPPO's output gain 0.01), so the first
// actions are near tanh(0). The value network (same size) sees the critic_input (the global
// state, or every observation concatenated) and, in a unit of several agents, the agent's own
// observation first (so that it can tell them apart, as MADDPG's shared critic); with
// ppo_value_norm it predicts value targets normalised by the unit's ValueNorm (ppo.hpp).
//
// Collection: act(rollout) samples z ~ N(mu, sigma) (draws in the units', agents', worlds' and
// dimensions' order) and keeps o, z and log pi(u|o) at the rollout's row t; store() keeps the
// value input and V(s), V(s') (s' the final state of an ended episode), the rewards and the
// episode ends, and advances t. The rollout, T = ppo_rollout_length rows of every world, is
// sized once at construction: act and store allocate nothing.
//
// Update: one update round per epoch, so update_ready() is true ppo_epochs times per full
// rollout. The first round computes GAE, updates the ValueNorm with the returns, normalises the
// advantages over the unit's rollout and keeps the normalised targets and old values. Every
// round draws one permutation per unit (in the units' order) and takes ppo_minibatches
// minibatches of it; per minibatch one Adam step (eps 1e-5) of each actor (with its log-std)
// and value network, on gradients clipped to ppo_max_grad_norm in global norm per network. A
// minibatch's columns are split into blocks of kBlockCols over the pool's threads, and the
// blocks' gradients are summed in their order, so that nothing depends on the thread count.
// The last round clears the rollout (t = 0). progress(): since_update = t x n_worlds; rounds:
// epochs done; losses: the last epoch's mean value loss (critic) and surrogate loss minus the
// entropy bonus (actor), averaged over minibatches and units.
//
// Checkpoint tensors per unit u: "actor.<u>" (MLP as TensorWriter::add_mlp), "log_std.<u>"
// (F32 [2]), "adam.actor.<u>.{m,v,t}", "adam.log_std.<u>.{m,v}" (F32 [2]; the actor's t),
// "critic.<u>", "adam.critic.<u>.{m,v,t}", "value_norm.<u>" (F64 [3]: mean_acc, sq_acc,
// debias); with the storage "rollout.cursor" (I64 [2]: t, epochs done), "rollout.terminated"
// and "rollout.ended" (U8 [t W]) and, n = t W k columns of unit u of k agents (column
// t W k + j W + w is agent j of world w at step t), "rollout.<u>.{obs,critic_in,z}" (F32 [n, d])
// and "rollout.<u>.{logp,value,next_value,reward}" (F32 [n]); between epochs also
// "rollout.<u>.{adv,target,value_old}" (F32 [n]).
#pragma once

#include <cstdint>
#include <vector>

#include "dener/core/learn/learner.hpp"
#include "dener/core/learn/mappo/ppo.hpp"
#include "dener/core/learn/mlp.hpp"

namespace dener::core::learn::mappo {

// Adam (TF's formulation, as mlp.hpp's) for the two log-std entries.
struct VecAdam {
  Vec m = Vec::Zero(2), v = Vec::Zero(2);
  float lr = 7e-4f, beta1 = 0.9f, beta2 = 0.999f, eps = 1e-5f;
  // One step at the actor's step count t (already advanced by its own step).
  void step(Vec& p, const Vec& g, int64_t t);
};

// A unit's shapes from the layout and config alone (for learner_tensors).
struct UnitShape {
  std::vector<int32_t> agents;
  int32_t obs_dim = 0;
  bool own_obs_in_critic = false;
  std::vector<int32_t> actor, critic;  // layer sizes, input first
};
std::vector<UnitShape> unit_shapes(const AgentLayout& layout, const TrainerConfig& cfg);

// One unit's rollout: column t W k + j W + w is agent j of world w at step t.
struct Rollout {
  Mat obs, critic_in, z;                             // obs_dim / critic_dim / 2 x N
  Eigen::RowVectorXf logp, value, next_value, reward;  // V unnormalised
  Eigen::RowVectorXf adv, target, value_old;         // from GAE, per rollout (normalised)
};

struct Unit {
  std::vector<int32_t> agents;
  int32_t obs_dim = 0, critic_dim = 0;
  bool own_obs_in_critic = false;
  MlpParams actor, critic;
  Vec log_std;
  Adam actor_opt, critic_opt;
  VecAdam log_std_opt;
  ValueNorm value_norm;
  Rollout roll;
  // act() / store() scratch, sized at construction.
  Mat act_obs, next_in;
  MlpCache act_cache, value_cache;
  // The update's: gradients summed over the blocks, and the permutation of this epoch.
  MlpParams actor_grad, critic_grad;
  Vec log_std_grad;
  std::vector<int64_t> perm;
};

class MappoLearner final : public Learner {
 public:
  // Networks initialised from the stream derive_seed(cfg.seed, 1).
  MappoLearner(const AgentLayout& layout, const TrainerConfig& cfg);

  void act(const double* obs, int32_t n_worlds, ActMode mode, int64_t episode, Rng& rng,
           double* actions) override;
  double noise_std(int64_t episode) const override;

  bool needs_state() const override { return cfg_.critic_input == CriticInput::state; }
  void store(const VecTransition& step) override;
  bool update_ready() const override { return t_ == cfg_.ppo_rollout_length; }
  void update(Rng& rng, ThreadPool& pool) override;

  LearnerProgress progress() const override;
  void restore_progress(const LearnerProgress& p) override;

  static std::vector<TensorSpec> tensors(const AgentLayout& layout, const TrainerConfig& cfg);
  void save(TensorWriter& w, bool include_storage) const override;
  void load(const TensorReader& r) override;
  void save_actors(TensorWriter& w) const override;
  std::vector<ActorUnit> actor_units() const override;

  // For tests and benchmarks.
  std::vector<Unit>& units() { return units_; }
  const std::vector<Unit>& units() const { return units_; }
  int32_t rollout_row() const { return t_; }
  int32_t epoch() const { return epoch_; }
  const PpoSettings& settings() const { return ppo_; }

  static constexpr Eigen::Index kBlockCols = 256;

 private:
  struct Block {
    size_t unit = 0;
    Eigen::Index begin = 0, end = 0;  // positions [begin, end) of the unit's minibatch
    Mat obs, critic_in, z, dmu, dv;
    Eigen::RowVectorXf logp_old, adv, target, value_old;
    MlpCache actor_cache, critic_cache;
    MlpParams actor_grad, critic_grad;
    Eigen::Vector2d log_std_grad;
    double surrogate = 0.0, value = 0.0;
  };
  Eigen::Index unit_cols(const Unit& u) const;
  // The value input of unit u for step `st` (next: of the step's next_obs / next_state) into
  // out's columns [0, W k).
  void critic_input(const Unit& u, const VecTransition& st, bool next, Eigen::Ref<Mat> out) const;
  void prepare_rollout();  // GAE, ValueNorm, advantage normalisation (the first epoch)
  void run_block(Block& b, Eigen::Index mb_begin);
  void step_unit(size_t u, int64_t mb_total);
  void load_rollout(const TensorReader& r);

  AgentLayout layout_;
  TrainerConfig cfg_;
  PpoSettings ppo_;
  std::vector<Unit> units_;
  std::vector<Block> blocks_;
  int32_t t_ = 0, epoch_ = 0;
  bool rollout_loaded_ = false;
  std::vector<uint8_t> terminated_, ended_;  // [T][W]
  std::vector<int64_t> mb_begin_, mb_size_;  // per unit, the current minibatch's positions
  std::vector<double> unit_actor_, unit_value_;  // per unit, this epoch's summed losses
  int64_t rounds_ = 0;
  Losses last_;
};

}  // namespace dener::core::learn::mappo
