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

#include <cstdint>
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

  // Scratch of this unit's update (sizes fixed by the unit, so reuse never reallocates).
  MlpCache actor_cache, critic_cache, target_cache;
  MlpParams actor_grad;
  std::vector<MlpParams> critic_grad;
  Mat obs, next_obs, x, x_next, y, q_next, dq, pre, act, dpre;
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
  void gather_obs(const ReplayBuffer& buf, const std::vector<int64_t>& idx, const Unit& u, bool next, Mat& out) const;
  // A critic's input [own obs; state; joint actions] for the unit's columns; own = null: the
  // input of every unit whose critic does not see its own observation, one column per row.
  void build_critic_input(const ReplayBuffer& buf, const std::vector<int64_t>& idx, const Unit* own, bool next,
                          const Mat& joint_actions, Mat& out) const;
  // The parts of update(), in its order.
  // act_buf_: the stored joint actions of the batch.
  void gather_joint_actions(const ReplayBuffer& buf, const std::vector<int64_t>& idx);
  // next_act_: every agent's target action on the next observations (with TD3's smoothing).
  void target_joint_actions(const ReplayBuffer& buf, const std::vector<int64_t>& idx, Rng& rng, ThreadPool& pool);
  // u.y: the TD targets r + gamma (1 - done) min_c Q'_c(s', a'), from the critic input x_next.
  void td_targets(const ReplayBuffer& buf, const std::vector<int64_t>& idx, Unit& u, const Mat& x_next);
  // One Adam step of each critic on input x towards u.y; returns the first critic's TD loss.
  double update_critics(Unit& u, const Mat& x);
  // One Adam step of the actor, maximising Q_0(s, a_1 .. mu(o_i) .. a_n) with a small penalty
  // on the pre-tanh values (x with the unit's actions replaced, in u.x); returns its loss.
  double update_actor(const ReplayBuffer& buf, const std::vector<int64_t>& idx, Unit& u, const Mat& x);
  // The Polyak step of the unit's target networks.
  void update_targets(Unit& u);
  // Unit i's part of a round, from u.x on (the steps above in their order); its losses go to
  // unit_losses_[i]. Touches only unit i's networks and scratch: units run in parallel.
  void update_unit(const ReplayBuffer& buf, const std::vector<int64_t>& idx, bool update_actors, size_t i);
  // What the pool's jobs need, behind one pointer (a std::function holds it without allocating).
  struct RoundJob {
    Maddpg* self;
    const ReplayBuffer* buf;
    const std::vector<int64_t>* idx;
    bool update_actors;
  };

  AgentLayout layout_;
  TrainerConfig cfg_;
  std::vector<Unit> units_;
  int64_t rounds_ = 0;
  Mat act_buf_, next_act_, act_obs_, act_out_;  // joint actions [2A x B], act() scratch
  // [state; joint actions] and [next state; next joint actions] of the batch, built once per
  // round for all the units whose critic does not see the own observation (without sharing:
  // all 11), which read them in parallel; only the actor step copies x to change its actions.
  Mat x_joint_, x_joint_next_;
  std::vector<Losses> unit_losses_;              // of this round, per unit
  Losses last_;
};

}  // namespace dener::core::learn::maddpg
