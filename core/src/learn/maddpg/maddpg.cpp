#include "dener/core/learn/maddpg/maddpg.hpp"

#include <algorithm>
#include <cmath>

namespace dener::core::learn::maddpg {
namespace {

float clip1(double v) { return static_cast<float>(std::clamp(v, -1.0, 1.0)); }

UnitShape shape_of(const AgentLayout& layout, const TrainerConfig& cfg, std::vector<int32_t> agents, bool own_obs) {
  UnitShape s;
  s.obs_dim = layout.obs_dim[static_cast<size_t>(agents.front())];
  s.agents = std::move(agents);
  s.own_obs_in_critic = own_obs;
  s.actor = mlp_sizes(s.obs_dim, cfg.hidden, cfg.layers, 2);
  s.critic = mlp_sizes((own_obs ? s.obs_dim : 0) + layout.state_len + 2 * layout.n_agents, cfg.hidden, cfg.layers, 1);
  s.n_critics = cfg.twin_critics ? 2 : 1;
  return s;
}

}  // namespace

std::vector<UnitShape> unit_shapes(const AgentLayout& layout, const TrainerConfig& cfg) {
  // Units: one per agent, or the pursuers together with sharing. Evaders are always their own.
  std::vector<UnitShape> out;
  if (cfg.share_pursuers) {
    std::vector<int32_t> pursuers;
    for (int32_t i = 0; i < layout.n_pursuers; ++i) pursuers.push_back(i);
    out.push_back(shape_of(layout, cfg, std::move(pursuers), true));
  } else {
    for (int32_t i = 0; i < layout.n_pursuers; ++i) out.push_back(shape_of(layout, cfg, {i}, false));
  }
  for (int32_t i = layout.n_pursuers; i < layout.n_agents; ++i) out.push_back(shape_of(layout, cfg, {i}, false));
  return out;
}

int32_t Maddpg::critic_dim(const Unit& u) const {
  return (u.own_obs_in_critic ? u.obs_dim : 0) + layout_.state_len + 2 * layout_.n_agents;
}

Maddpg::Maddpg(const AgentLayout& layout, const TrainerConfig& cfg, Rng& rng) : layout_(layout), cfg_(cfg) {
  for (UnitShape& s : unit_shapes(layout, cfg)) {
    Unit& u = units_.emplace_back();
    u.agents = std::move(s.agents);
    u.obs_dim = s.obs_dim;
    u.own_obs_in_critic = s.own_obs_in_critic;
    u.actor = make_mlp(s.actor, rng);
    u.actor_target = u.actor;
    u.actor_opt.emplace_back(u.actor, static_cast<float>(cfg.actor_lr));
    u.actor_grad = zeros_like(u.actor);
    for (int32_t c = 0; c < s.n_critics; ++c) {
      u.critic.push_back(make_mlp(s.critic, rng));
      u.critic_target.push_back(u.critic.back());
      u.critic_opt.emplace_back(u.critic.back(), static_cast<float>(cfg.critic_lr));
      u.critic_grad.push_back(zeros_like(u.critic.back()));
    }
  }
  unit_losses_.assign(units_.size(), Losses{});
}

void Maddpg::act(const double* obs, int32_t n_worlds, double noise_std, Rng& rng, double* actions) {
  const int32_t stride = layout_.obs_stride, na = layout_.n_agents;
  for (Unit& u : units_) {
    const int32_t k_agents = static_cast<int32_t>(u.agents.size());
    const Eigen::Index cols = static_cast<Eigen::Index>(k_agents) * n_worlds;
    act_obs_.resize(u.obs_dim, cols);
    for (int32_t k = 0; k < k_agents; ++k)
      for (int32_t w = 0; w < n_worlds; ++w) {
        const double* o = obs + (static_cast<size_t>(w) * na + u.agents[k]) * stride;
        for (int32_t d = 0; d < u.obs_dim; ++d) act_obs_(d, k * n_worlds + w) = static_cast<float>(o[d]);
      }
    const Mat& pre = mlp_forward(u.actor, act_obs_, u.act_cache);
    for (int32_t k = 0; k < k_agents; ++k)
      for (int32_t w = 0; w < n_worlds; ++w) {
        double* a = actions + (static_cast<size_t>(w) * na + u.agents[k]) * 2;
        for (int32_t d = 0; d < 2; ++d) {
          double v = std::tanh(static_cast<double>(pre(d, k * n_worlds + w)));
          if (noise_std > 0.0) v += noise_std * rng.normal();
          a[d] = std::clamp(v, -1.0, 1.0);
        }
      }
  }
}

Eigen::Index Maddpg::unit_cols(const Unit& u) const {
  return static_cast<Eigen::Index>(u.agents.size()) * batch_;
}

void Maddpg::prepare(Eigen::Index n) {
  if (n == batch_) return;
  batch_ = n;
  const Eigen::Index joint_rows = layout_.state_len + 2 * layout_.n_agents;
  act_buf_.resize(2 * layout_.n_agents, n);
  next_act_.resize(2 * layout_.n_agents, n);
  x_joint_.resize(joint_rows, n);
  x_joint_next_.resize(joint_rows, n);
  obs_joint_.resize(static_cast<Eigen::Index>(layout_.n_agents) * layout_.obs_stride, n);
  obs_joint_next_.resize(obs_joint_.rows(), n);
  blocks_.clear();
  unit_blocks_.assign(units_.size(), 0);
  blocks_left_ = std::make_unique<std::atomic<int32_t>[]>(units_.size());
  for (size_t i = 0; i < units_.size(); ++i) {
    Unit& u = units_[i];
    const Eigen::Index cols = unit_cols(u);
    // Only units of several agents copy their observations (unit_obs).
    u.obs.resize(u.obs_dim, u.agents.size() > 1 ? cols : 0);
    u.next_obs.resize(u.obs_dim, u.agents.size() > 1 ? cols : 0);
    if (u.own_obs_in_critic) {
      u.x.resize(critic_dim(u), cols);
      u.x_next.resize(critic_dim(u), cols);
    }
    u.y.resize(1, cols);
    u.next_tanh.resize(2, cols);
    u.pre.resize(2, cols);
    u.act.resize(2, cols);
    for (Eigen::Index b = 0; b < cols; b += kBlockCols) {
      ColumnBlock& blk = blocks_.emplace_back();
      ++unit_blocks_[i];
      blk.unit = i;
      blk.begin = b;
      blk.end = std::min(cols, b + kBlockCols);
      blk.actor_grad = zeros_like(u.actor);
      for (const MlpParams& c : u.critic) blk.critic_grad.push_back(zeros_like(c));
    }
  }
}

// Calls fn(k, begin, end) for every agent k of a unit with columns in [c0, c1): [begin, end) is
// that part, column c is agent k on transition c - k n (without a division per column).
template <class Fn>
void for_each_agent(Eigen::Index c0, Eigen::Index c1, Eigen::Index n, Fn fn) {
  for (Eigen::Index k = c0 / n, begin = c0; begin < c1; ++k) {
    const Eigen::Index end = std::min(c1, (k + 1) * n);
    fn(k, begin, end);
    begin = end;
  }
}

void Maddpg::gather_joint_obs(const ReplayBuffer& buf, const std::vector<int64_t>& idx, bool next,
                              Eigen::Index begin, Eigen::Index end) {
  Mat& out = next ? obs_joint_next_ : obs_joint_;
  const Eigen::Index rows = out.rows();
  for (Eigen::Index b = begin; b < end; ++b) {
    const int64_t t = idx[static_cast<size_t>(b)];
    const float* row = next ? buf.next_obs(t) : buf.obs(t);
    std::copy(row, row + rows, &out(0, b));
  }
}

Eigen::Ref<const Mat> Maddpg::unit_obs(Unit& u, bool next, Eigen::Index begin, Eigen::Index end) {
  const Mat& joint = next ? obs_joint_next_ : obs_joint_;
  const Eigen::Index len = end - begin;
  // One agent: its rows of the batch's observations, read in place (an outer-strided view).
  if (u.agents.size() == 1)
    return joint.block(static_cast<Eigen::Index>(u.agents.front()) * layout_.obs_stride, begin, u.obs_dim, len);
  Mat& out = next ? u.next_obs : u.obs;
  for_each_agent(begin, end, batch_, [&](Eigen::Index k, Eigen::Index c0, Eigen::Index c1) {
    const Eigen::Index row = static_cast<Eigen::Index>(u.agents[static_cast<size_t>(k)]) * layout_.obs_stride;
    out.middleCols(c0, c1 - c0) = joint.block(row, c0 - k * batch_, u.obs_dim, c1 - c0);
  });
  return out.middleCols(begin, len);
}

void Maddpg::build_critic_input(const ReplayBuffer& buf, const std::vector<int64_t>& idx, const Unit* own, bool next,
                                const Mat* joint, Eigen::Index begin, Eigen::Index end, Mat& out) const {
  const bool from_state = buf.shape().state_len > 0;
  for_each_agent(begin, end, batch_, [&](Eigen::Index k, Eigen::Index c0, Eigen::Index c1) {
    for (Eigen::Index c = c0; c < c1; ++c) {
      const Eigen::Index b = c - k * batch_;
      const int64_t t = idx[static_cast<size_t>(b)];
      float* col = &out(0, c);
      const float* o = next ? buf.next_obs(t) : buf.obs(t);
      if (own) {
        const float* mine = o + static_cast<size_t>(own->agents[static_cast<size_t>(k)]) * layout_.obs_stride;
        col = std::copy(mine, mine + own->obs_dim, col);
      }
      const float* base = from_state ? (next ? buf.next_state(t) : buf.state(t)) : o;
      col = std::copy(base, base + layout_.state_len, col);
      if (joint) std::copy(&(*joint)(0, b), &(*joint)(0, b) + 2 * layout_.n_agents, col);
    }
  });
}

void Maddpg::target_actor_block(ColumnBlock& blk) {
  Unit& u = units_[blk.unit];
  const Eigen::Index len = blk.end - blk.begin;
  // tanh in float, Eigen's vectorised one (as the actor step's): in double it is a scalar call
  // per value, 1.4% of a round.
  u.next_tanh.middleCols(blk.begin, len) =
      mlp_forward(u.actor_target, unit_obs(u, true, blk.begin, blk.end), blk.actor_target_cache).array().tanh().cast<double>();
  if (cfg_.target_noise == 0.0) set_target_actions(u, blk.begin, blk.end, nullptr);
}

void Maddpg::set_target_actions(const Unit& u, Eigen::Index begin, Eigen::Index end, Rng* rng) {
  const Eigen::Index act_rows = layout_.state_len;
  for_each_agent(begin, end, batch_, [&](Eigen::Index k, Eigen::Index c0, Eigen::Index c1) {
    for (Eigen::Index c = c0; c < c1; ++c)
      for (int d = 0; d < 2; ++d) {
        double a = u.next_tanh(d, c);
        if (rng) a += std::clamp(cfg_.target_noise * rng->normal(), -cfg_.target_noise_clip, cfg_.target_noise_clip);
        const Eigen::Index row = 2 * u.agents[static_cast<size_t>(k)] + d, b = c - k * batch_;
        next_act_(row, b) = clip1(a);
        x_joint_next_(act_rows + row, b) = next_act_(row, b);
      }
  });
}

void Maddpg::critic_block(const ReplayBuffer& buf, const std::vector<int64_t>& idx, ColumnBlock& blk) {
  Unit& u = units_[blk.unit];
  const Eigen::Index len = blk.end - blk.begin, cols = unit_cols(u);
  // Without the own observation, a unit has one column per transition: its columns are the
  // shared inputs' columns.
  if (u.own_obs_in_critic) {
    build_critic_input(buf, idx, &u, false, &act_buf_, blk.begin, blk.end, u.x);
    build_critic_input(buf, idx, &u, true, &next_act_, blk.begin, blk.end, u.x_next);
  }
  const auto x = (u.own_obs_in_critic ? u.x : x_joint_).middleCols(blk.begin, len);
  const auto x_next = (u.own_obs_in_critic ? u.x_next : x_joint_next_).middleCols(blk.begin, len);
  blk.q_next = mlp_forward(u.critic_target[0], x_next, blk.critic_target_cache);
  for (size_t c = 1; c < u.critic_target.size(); ++c)
    blk.q_next = blk.q_next.cwiseMin(mlp_forward(u.critic_target[c], x_next, blk.critic_target_cache));
  const float gamma = static_cast<float>(cfg_.gamma);
  for_each_agent(blk.begin, blk.end, batch_, [&](Eigen::Index k, Eigen::Index c0, Eigen::Index c1) {
    const int32_t agent = u.agents[static_cast<size_t>(k)];
    for (Eigen::Index c = c0; c < c1; ++c) {
      const int64_t t = idx[static_cast<size_t>(c - k * batch_)];
      u.y(0, c) = buf.rew(t)[agent] + gamma * (1.0f - buf.done(t)) * blk.q_next(0, c - blk.begin);
    }
  });
  for (size_t c = 0; c < u.critic.size(); ++c) {
    blk.dq = mlp_forward(u.critic[c], x, blk.critic_cache) - u.y.middleCols(blk.begin, len);
    if (c == 0) blk.critic_sq = blk.dq.squaredNorm();
    blk.dq *= 2.0f / static_cast<float>(cols);
    blk.critic_grad[c].set_zero();
    mlp_backward(u.critic[c], x, blk.critic_cache, blk.dq, &blk.critic_grad[c], nullptr);
  }
}

bool Maddpg::last_block_of_unit(size_t i) {
  // acq_rel: the last block sees every other block's writes (their gradients) before its step.
  return blocks_left_[i].fetch_sub(1, std::memory_order_acq_rel) == 1;
}

void Maddpg::step_critics(size_t i) {
  Unit& u = units_[i];
  const float clip = static_cast<float>(cfg_.grad_clip);
  double sq = 0.0;
  for (const ColumnBlock& blk : blocks_)
    if (blk.unit == i) sq += blk.critic_sq;
  unit_losses_[i].critic = sq / static_cast<double>(unit_cols(u));
  for (size_t c = 0; c < u.critic.size(); ++c) {
    // The blocks' gradients in their order (blocks_ holds each unit's contiguously): the same
    // sum whatever thread computed which block.
    u.critic_grad[c].set_zero();
    for (const ColumnBlock& blk : blocks_)
      if (blk.unit == i) u.critic_grad[c].add(blk.critic_grad[c]);
    clip_grad_norm_per_tensor(u.critic_grad[c], clip);
    u.critic_opt[c].step(u.critic[c], u.critic_grad[c]);
  }
}

void Maddpg::actor_block(ColumnBlock& blk) {
  Unit& u = units_[blk.unit];
  const Eigen::Index len = blk.end - blk.begin, cols = unit_cols(u), n = batch_;
  const float reg = static_cast<float>(cfg_.actor_reg);
  const Eigen::Ref<const Mat> obs = unit_obs(u, false, blk.begin, blk.end);
  auto pre = u.pre.middleCols(blk.begin, len);
  auto act = u.act.middleCols(blk.begin, len);
  pre = mlp_forward(u.actor, obs, blk.actor_cache);
  act = pre.array().tanh();
  // Q_0 on the critic input with each column's agent's stored action a replaced by mu(o): the
  // input's first-layer product plus W_0[:, a's rows] (mu - a), a rank-2 correction per agent,
  // so the input (shared by the units) is neither copied nor changed.
  const Mat& x_all = u.own_obs_in_critic ? u.x : x_joint_;
  const auto x = x_all.middleCols(blk.begin, len);
  const Mat& w0 = u.critic[0].w[0];
  Mat& z0 = mlp_first_layer(u.critic[0], x, blk.critic_cache);
  // Sized to the block once: with sharing, the block's agents take parts of it of other widths.
  blk.delta.resize(2, len);
  for_each_agent(blk.begin, blk.end, n, [&](Eigen::Index k, Eigen::Index c0, Eigen::Index c1) {
    const Eigen::Index row = act_row(u) + 2 * u.agents[static_cast<size_t>(k)];
    auto delta = blk.delta.leftCols(c1 - c0);
    delta = u.act.middleCols(c0, c1 - c0) - x_all.block(row, c0, 2, c1 - c0);
    z0.middleCols(c0 - blk.begin, c1 - c0).noalias() += w0.middleCols(row, 2) * delta;
  });
  const Mat& q = mlp_finish_forward(u.critic[0], blk.critic_cache);
  blk.q_sum = q.sum();
  blk.pre_sq = pre.squaredNorm();
  // Back through the critic to its first layer (dz_0), then to the actions: of dL/dx = W_0^T dz_0
  // only the 2 rows of each agent's own action are needed, for that agent's columns.
  blk.dq.setConstant(1, len, -1.0f / static_cast<float>(cols));
  mlp_backward(u.critic[0], x, blk.critic_cache, blk.dq, nullptr, nullptr);
  const Mat& dz0 = blk.critic_cache.dz[0];
  blk.dpre.resize(2, len);
  for_each_agent(blk.begin, blk.end, n, [&](Eigen::Index k, Eigen::Index c0, Eigen::Index c1) {
    const Eigen::Index row = act_row(u) + 2 * u.agents[static_cast<size_t>(k)];
    auto dpre = blk.dpre.middleCols(c0 - blk.begin, c1 - c0);
    dpre.setZero();
    add_product(dpre, w0.middleCols(row, 2).transpose(), dz0.middleCols(c0 - blk.begin, c1 - c0));
  });
  blk.dpre.array() = blk.dpre.array() * (1.0f - act.array().square()) +
                     (2.0f * reg / static_cast<float>(2 * cols)) * pre.array();
  blk.actor_grad.set_zero();
  mlp_backward(u.actor, obs, blk.actor_cache, blk.dpre, &blk.actor_grad, nullptr);
}

void Maddpg::step_actor(size_t i) {
  Unit& u = units_[i];
  const Eigen::Index cols = unit_cols(u);
  double q_sum = 0.0, pre_sq = 0.0;
  for (const ColumnBlock& blk : blocks_)
    if (blk.unit == i) q_sum += blk.q_sum, pre_sq += blk.pre_sq;
  unit_losses_[i].actor =
      -q_sum / static_cast<double>(cols) + cfg_.actor_reg * pre_sq / static_cast<double>(2 * cols);
  u.actor_grad.set_zero();
  for (const ColumnBlock& blk : blocks_)
    if (blk.unit == i) u.actor_grad.add(blk.actor_grad);
  clip_grad_norm_per_tensor(u.actor_grad, static_cast<float>(cfg_.grad_clip));
  u.actor_opt[0].step(u.actor, u.actor_grad);
  const float tau = static_cast<float>(cfg_.tau);
  u.actor_target.polyak_from(u.actor, tau);
  for (size_t c = 0; c < u.critic.size(); ++c) u.critic_target[c].polyak_from(u.critic[c], tau);
}

Maddpg::Losses Maddpg::update(const ReplayBuffer& buf, const std::vector<int64_t>& idx, Rng& rng, ThreadPool& pool) {
  const bool update_actors = rounds_ % cfg_.policy_delay == 0;
  const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
  prepare(n);
  const bool joint = std::any_of(units_.begin(), units_.end(), [](const Unit& u) { return !u.own_obs_in_critic; });
  // Each phase's tasks write disjoint columns of the units' scratch, or their own block's.
  // First the batch's inputs, per chunk of kBlockCols transitions: the joint observations and
  // next observations (which the units read in place or copy from, instead of each gathering
  // its rows from the buffer), the joint actions, and the shared critic inputs but for the next
  // joint actions, which set_target_actions writes.
  const int64_t n_blocks = static_cast<int64_t>(blocks_.size());
  const int64_t chunks = (n + kBlockCols - 1) / kBlockCols, inputs = joint ? 4 : 3;
  pool.parallel_for(inputs * chunks, [this, &buf, &idx, joint, inputs](int64_t i) {
    const int64_t what = i % inputs;  // 0, 1: obs, next obs; 2: actions (and x_joint_); 3: x_joint_next_
    const Eigen::Index begin = (i / inputs) * kBlockCols;
    const Eigen::Index end = std::min<Eigen::Index>(batch_, begin + kBlockCols);
    if (what < 2) return gather_joint_obs(buf, idx, what == 1, begin, end);
    if (what == 3) return build_critic_input(buf, idx, nullptr, true, nullptr, begin, end, x_joint_next_);
    for (Eigen::Index b = begin; b < end; ++b) {
      const float* a = buf.act(idx[static_cast<size_t>(b)]);
      std::copy(a, a + 2 * layout_.n_agents, &act_buf_(0, b));
    }
    if (joint) build_critic_input(buf, idx, nullptr, false, &act_buf_, begin, end, x_joint_);
  });
  pool.parallel_for(n_blocks, [this](int64_t i) { target_actor_block(blocks_[static_cast<size_t>(i)]); });
  // With TD3's smoothing noise, the draws in the units' and columns' order: one stream
  // whatever the threads (without, the blocks wrote the target actions themselves).
  if (cfg_.target_noise > 0.0)
    for (const Unit& u : units_) set_target_actions(u, 0, unit_cols(u), &rng);
  auto reset_counters = [this] {
    for (size_t i = 0; i < units_.size(); ++i) blocks_left_[i].store(unit_blocks_[i], std::memory_order_relaxed);
  };
  reset_counters();
  pool.parallel_for(n_blocks, [this, &buf, &idx](int64_t i) {
    ColumnBlock& blk = blocks_[static_cast<size_t>(i)];
    critic_block(buf, idx, blk);
    if (last_block_of_unit(blk.unit)) step_critics(blk.unit);
  });
  if (update_actors) {
    reset_counters();
    pool.parallel_for(n_blocks, [this](int64_t i) {
      ColumnBlock& blk = blocks_[static_cast<size_t>(i)];
      actor_block(blk);
      if (last_block_of_unit(blk.unit)) step_actor(blk.unit);
    });
  }
  Losses losses;
  for (const Losses& l : unit_losses_) {
    losses.critic += l.critic;
    if (update_actors) losses.actor += l.actor;
  }
  losses.critic /= static_cast<double>(units_.size());
  if (update_actors)
    losses.actor /= static_cast<double>(units_.size());
  else
    losses.actor = last_.actor;
  last_ = losses;
  ++rounds_;
  return losses;
}

}  // namespace dener::core::learn::maddpg
