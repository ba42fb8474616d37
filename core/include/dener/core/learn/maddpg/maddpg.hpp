// MADDPG (Lowe et al. 2017, openai/maddpg) for continuous actions: decentralised actors
// mu_i(o_i) -> u in [-1, 1]^2 (tanh), centralised critics Q_i(s, a_1 .. a_n), with optional
// parameter sharing across the pursuers and TD3's twin critics, target smoothing and delayed
// actor updates.
//
// A "unit" is one set of networks and the agents that use them: every agent its own unit, or,
// with sharing, one unit for all pursuers. A shared critic also sees the agent's own
// observation, so that it can tell the pursuers apart.
//
// One update round samples one batch of indices for every unit (as openai/maddpg does) and
// computes every agent's target action once (openai/maddpg recomputes them per agent, after
// earlier agents' targets moved by tau; the difference is one Polyak step).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "dener/core/learn/learner.hpp"
#include "dener/core/learn/maddpg/replay.hpp"
#include "dener/core/learn/mlp.hpp"
#include "dener/core/learn/trainer_config.hpp"
#include "dener/core/rng.hpp"
#include "dener/core/thread_pool.hpp"

namespace dener::core::learn::maddpg {

struct Unit {
  std::vector<int32_t> agents;
  int32_t obs_dim = 0;
  bool own_obs_in_critic = false;

  MlpParams actor, actor_target;
  std::vector<MlpParams> critic, critic_target;  // one, or two with twin critics
  std::vector<Adam> critic_opt;
  std::vector<Adam> actor_opt;  // exactly one (a vector only to allow default construction)

  // Scratch of this unit's update, one column per (agent, transition) pair: column k B + b is
  // the unit's k-th agent on transition b of a batch of B. Each block of columns (ColumnBlock)
  // writes only its own columns; sizes are fixed by the unit, so reuse never reallocates.
  Mat obs, next_obs, x, x_next, y, pre, act;
  Eigen::Matrix<double, 2, Eigen::Dynamic> next_tanh;  // tanh of the target actor's output
  MlpCache act_cache;                 // act()'s, on the worlds' observations
  MlpParams actor_grad;               // the round's gradients, summed over the blocks
  std::vector<MlpParams> critic_grad;
};

// A unit as the constructor makes it, without its networks: agents and layer sizes (from the
// layout and the config alone), so that a checkpoint's tensors can be checked against them
// before anything is allocated.
struct UnitShape {
  std::vector<int32_t> agents;
  int32_t obs_dim = 0;
  bool own_obs_in_critic = false;
  std::vector<int32_t> actor, critic;  // layer sizes, input first
  int32_t n_critics = 1;
};
std::vector<UnitShape> unit_shapes(const AgentLayout& layout, const TrainerConfig& cfg);

class Maddpg {
 public:
  Maddpg(const AgentLayout& layout, const TrainerConfig& cfg, Rng& init_rng);

  const AgentLayout& layout() const { return layout_; }
  std::vector<Unit>& units() { return units_; }
  const std::vector<Unit>& units() const { return units_; }
  int32_t critic_dim(const Unit& u) const;

  // Actions for n_worlds worlds: obs [W][A][obs_stride], actions [W][A][2]. With
  // noise_std > 0, Gaussian noise from rng is added before clipping to [-1, 1].
  void act(const double* obs, int32_t n_worlds, double noise_std, Rng& rng, double* actions);

  // critic: mean over units of the (first) critic's TD loss; actor: mean over units of the
  // actor loss (of the last actor update).
  using Losses = learn::Losses;
  // One update round on the transitions idx of buf. rng draws TD3 target-smoothing noise. The
  // units' networks are updated in parallel on pool's threads; the result does not depend on
  // how many there are.
  Losses update(const ReplayBuffer& buf, const std::vector<int64_t>& idx, Rng& rng, ThreadPool& pool);

  int64_t rounds() const { return rounds_; }
  void set_rounds(int64_t r) { rounds_ = r; }
  // The losses of the latest round (the actor's from its latest update), for checkpoints.
  const Losses& last_losses() const { return last_; }
  void set_last_losses(const Losses& l) { last_ = l; }

 private:
  // A round is done on blocks of at most kBlockCols columns of one unit: a block's activations
  // stay in the L2 cache through its forward and backward passes (a whole unit's do not), and
  // the round's work splits into equal tasks for the threads (11 units do not split evenly
  // over 2 threads). The blocks depend on the batch size only, and their gradients are summed
  // in their order, so the result does not depend on the number of threads.
  static constexpr Eigen::Index kBlockCols = 256;
  struct ColumnBlock {
    size_t unit = 0;
    Eigen::Index begin = 0, end = 0;  // the unit's columns [begin, end)
    // One cache per network shape (an MlpCache resized to another shape reallocates).
    MlpCache actor_cache, critic_cache, actor_target_cache, critic_target_cache;
    MlpParams actor_grad;  // this block's share of the unit's gradients
    std::vector<MlpParams> critic_grad;
    Mat q_next, dq, dpre, delta;
    double critic_sq = 0.0, q_sum = 0.0, pre_sq = 0.0;  // sums for the losses
  };
  // Sizes the units' scratch and the blocks for a batch of n (allocates only when n changes).
  void prepare(Eigen::Index n);
  // Transitions [begin, end) of obs_joint_ (next: obs_joint_next_) from the buffer.
  void gather_joint_obs(const ReplayBuffer& buf, const std::vector<int64_t>& idx, bool next, Eigen::Index begin,
                        Eigen::Index end);
  // Unit u's observations (next: of the next step) for its columns [begin, end): a view of
  // obs_joint_ for a unit of one agent, else a copy into u.obs (u.next_obs).
  Eigen::Ref<const Mat> unit_obs(Unit& u, bool next, Eigen::Index begin, Eigen::Index end);
  // A critic's input [own obs; state; joint actions] for columns [begin, end) of the unit's;
  // own = null: the input of every unit whose critic does not see its own observation, one
  // column per transition; joint_actions = null: the action rows are left as they are.
  void build_critic_input(const ReplayBuffer& buf, const std::vector<int64_t>& idx, const Unit* own, bool next,
                          const Mat* joint_actions, Eigen::Index begin, Eigen::Index end, Mat& out) const;
  // The phases of update(), in its order; the block phases run in parallel over the blocks,
  // the unit phases over the units.
  // Block: the target actor on the next observations (tanh of its output into u.next_tanh),
  // and without TD3's smoothing noise the block's target actions (set_target_actions).
  void target_actor_block(ColumnBlock& blk);
  // next_act_ and the action rows of x_joint_next_ for unit u's columns [begin, end): its
  // agents' target actions, with smoothing noise from rng (null: none), clipped to [-1, 1].
  void set_target_actions(const Unit& u, Eigen::Index begin, Eigen::Index end, Rng* rng);
  // Block: the TD targets r + gamma (1 - done) min_c Q'_c(s', a') and each critic's gradient
  // of its TD loss.
  void critic_block(const ReplayBuffer& buf, const std::vector<int64_t>& idx, ColumnBlock& blk);
  // Unit: the critics' gradients summed over the blocks, clipped, one Adam step; done by the
  // task that finishes the unit's last block (a barrier less, and the units' steps spread).
  void step_critics(size_t i);
  // Block: the actor's gradient of -Q_0(s, a_1 .. mu(o_i) .. a_n) plus a small penalty on the
  // pre-tanh values, with Q_0 the stepped critic.
  void actor_block(ColumnBlock& blk);
  // Unit: the actor's gradient summed, clipped, one Adam step; the targets' Polyak step (as
  // step_critics, by the unit's last block).
  void step_actor(size_t i);
  // Counts a finished block of unit i in this phase; true for the one that finishes it.
  bool last_block_of_unit(size_t i);
  // The columns of unit u (agents x batch) and the critic row where the joint actions start.
  Eigen::Index unit_cols(const Unit& u) const;
  Eigen::Index act_row(const Unit& u) const { return critic_dim(u) - 2 * layout_.n_agents; }

  AgentLayout layout_;
  TrainerConfig cfg_;
  std::vector<Unit> units_;
  int64_t rounds_ = 0;
  Mat act_buf_, next_act_, act_obs_, act_out_;  // joint actions [2A x B], act() scratch
  // [state; joint actions] and [next state; next joint actions] of the batch, built once per
  // round for all the units whose critic does not see the own observation (without sharing:
  // all 11), which read them in parallel; the actor step changes its agent's actions by a
  // rank-2 correction of the critic's first layer, not in a copy.
  Mat x_joint_, x_joint_next_;
  // The batch's observations and next observations [A obs_stride x B], gathered once per round.
  Mat obs_joint_, obs_joint_next_;
  Eigen::Index batch_ = -1;                      // the batch size prepare() sized for
  std::vector<ColumnBlock> blocks_;              // every unit's, in the units' order
  std::vector<int32_t> unit_blocks_;             // blocks per unit
  std::unique_ptr<std::atomic<int32_t>[]> blocks_left_;  // per unit, in the current phase
  std::vector<Losses> unit_losses_;              // of this round, per unit
  Losses last_;
};

}  // namespace dener::core::learn::maddpg
