#include "dener/core/learn/maddpg/maddpg.hpp"

#include <algorithm>
#include <cmath>

namespace dener::core::learn::maddpg {
namespace {

std::vector<int32_t> sizes(int32_t in, int32_t hidden, int32_t layers, int32_t out) {
  std::vector<int32_t> s{in};
  for (int32_t l = 0; l < layers; ++l) s.push_back(hidden);
  s.push_back(out);
  return s;
}

float clip1(double v) { return static_cast<float>(std::clamp(v, -1.0, 1.0)); }

UnitShape shape_of(const AgentLayout& layout, const TrainerConfig& cfg, std::vector<int32_t> agents, bool own_obs) {
  UnitShape s;
  s.obs_dim = layout.obs_dim[static_cast<size_t>(agents.front())];
  s.agents = std::move(agents);
  s.own_obs_in_critic = own_obs;
  s.actor = sizes(s.obs_dim, cfg.hidden, cfg.layers, 2);
  s.critic = sizes((own_obs ? s.obs_dim : 0) + layout.state_len + 2 * layout.n_agents, cfg.hidden, cfg.layers, 1);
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
    const Mat& pre = mlp_forward(u.actor, act_obs_, u.actor_cache);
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

void Maddpg::gather_obs(const ReplayBuffer& buf, const std::vector<int64_t>& idx, const Unit& u, bool next,
                        Mat& out) const {
  const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
  out.resize(u.obs_dim, static_cast<Eigen::Index>(u.agents.size()) * n);
  for (size_t k = 0; k < u.agents.size(); ++k)
    for (Eigen::Index b = 0; b < n; ++b) {
      const float* row = (next ? buf.next_obs(idx[b]) : buf.obs(idx[b])) +
                         static_cast<size_t>(u.agents[k]) * layout_.obs_stride;
      std::copy(row, row + u.obs_dim, &out(0, static_cast<Eigen::Index>(k) * n + b));
    }
}

void Maddpg::build_critic_input(const ReplayBuffer& buf, const std::vector<int64_t>& idx, const Unit* own, bool next,
                                const Mat& joint, Mat& out) const {
  const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
  const bool from_state = buf.shape().state_len > 0;
  const size_t blocks = own ? own->agents.size() : 1;
  out.resize(own ? critic_dim(*own) : layout_.state_len + 2 * layout_.n_agents, static_cast<Eigen::Index>(blocks) * n);
  for (size_t k = 0; k < blocks; ++k)
    for (Eigen::Index b = 0; b < n; ++b) {
      float* col = &out(0, static_cast<Eigen::Index>(k) * n + b);
      const int64_t t = idx[b];
      const float* o = next ? buf.next_obs(t) : buf.obs(t);
      if (own) {
        const float* mine = o + static_cast<size_t>(own->agents[k]) * layout_.obs_stride;
        col = std::copy(mine, mine + own->obs_dim, col);
      }
      const float* base = from_state ? (next ? buf.next_state(t) : buf.state(t)) : o;
      col = std::copy(base, base + layout_.state_len, col);
      std::copy(&joint(0, b), &joint(0, b) + 2 * layout_.n_agents, col);
    }
}

void Maddpg::gather_joint_actions(const ReplayBuffer& buf, const std::vector<int64_t>& idx) {
  const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
  const int32_t na = layout_.n_agents;
  act_buf_.resize(2 * na, n);
  for (Eigen::Index b = 0; b < n; ++b) std::copy(buf.act(idx[b]), buf.act(idx[b]) + 2 * na, &act_buf_(0, b));
}

void Maddpg::target_joint_actions(const ReplayBuffer& buf, const std::vector<int64_t>& idx, Rng& rng, ThreadPool& pool) {
  const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
  next_act_.resize(2 * layout_.n_agents, n);
  // The target actors' forward passes in parallel (each unit writes only its own scratch); the
  // TD3 smoothing noise after them, in the units' order: one stream of draws whatever the threads.
  const RoundJob job{this, &buf, &idx, false};
  pool.parallel_for(static_cast<int64_t>(units_.size()), [&job](int64_t i) {
    Unit& u = job.self->units_[static_cast<size_t>(i)];
    job.self->gather_obs(*job.buf, *job.idx, u, true, u.next_obs);
    mlp_forward(u.actor_target, u.next_obs, u.target_cache);
  });
  for (Unit& u : units_) {
    const Mat& pre = u.target_cache.out;
    for (size_t k = 0; k < u.agents.size(); ++k)
      for (Eigen::Index b = 0; b < n; ++b)
        for (int d = 0; d < 2; ++d) {
          double a = std::tanh(static_cast<double>(pre(d, static_cast<Eigen::Index>(k) * n + b)));
          if (cfg_.target_noise > 0.0)
            a += std::clamp(cfg_.target_noise * rng.normal(), -cfg_.target_noise_clip, cfg_.target_noise_clip);
          next_act_(2 * u.agents[k] + d, b) = clip1(a);
        }
  }
}

void Maddpg::td_targets(const ReplayBuffer& buf, const std::vector<int64_t>& idx, Unit& u, const Mat& x_next) {
  const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
  const float gamma = static_cast<float>(cfg_.gamma);
  u.q_next = mlp_forward(u.critic_target[0], x_next, u.target_cache);
  for (size_t c = 1; c < u.critic_target.size(); ++c)
    u.q_next = u.q_next.cwiseMin(mlp_forward(u.critic_target[c], x_next, u.target_cache));
  u.y.resize(1, static_cast<Eigen::Index>(u.agents.size()) * n);
  for (size_t k = 0; k < u.agents.size(); ++k)
    for (Eigen::Index b = 0; b < n; ++b) {
      const Eigen::Index col = static_cast<Eigen::Index>(k) * n + b;
      const float r = buf.rew(idx[b])[u.agents[k]];
      u.y(0, col) = r + gamma * (1.0f - buf.done(idx[b])) * u.q_next(0, col);
    }
}

double Maddpg::update_critics(Unit& u, const Mat& x) {
  const Eigen::Index cols = x.cols();
  const float clip = static_cast<float>(cfg_.grad_clip);
  double loss = 0.0;
  for (size_t c = 0; c < u.critic.size(); ++c) {
    const Mat& q = mlp_forward(u.critic[c], x, u.critic_cache);
    u.dq = q - u.y;
    if (c == 0) loss = u.dq.squaredNorm() / static_cast<double>(cols);
    u.dq *= 2.0f / static_cast<float>(cols);
    u.critic_grad[c].set_zero();
    mlp_backward(u.critic[c], x, u.critic_cache, u.dq, &u.critic_grad[c], nullptr);
    clip_grad_norm_per_tensor(u.critic_grad[c], clip);
    u.critic_opt[c].step(u.critic[c], u.critic_grad[c]);
  }
  return loss;
}

double Maddpg::update_actor(const ReplayBuffer& buf, const std::vector<int64_t>& idx, Unit& u, const Mat& x) {
  const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
  const Eigen::Index cols = static_cast<Eigen::Index>(u.agents.size()) * n;
  const float clip = static_cast<float>(cfg_.grad_clip), reg = static_cast<float>(cfg_.actor_reg);
  // The critic's input with each of the unit's agents' stored action replaced by mu(o): in u.x
  // (the unit's own input, changed in place: the critics' update is done with it; the next round
  // rebuilds it), or a copy of the shared one.
  if (&x != &u.x) u.x = x;
  gather_obs(buf, idx, u, false, u.obs);
  u.pre = mlp_forward(u.actor, u.obs, u.actor_cache);
  u.act = u.pre.array().tanh();
  const Eigen::Index act_row = critic_dim(u) - 2 * layout_.n_agents;
  for (size_t k = 0; k < u.agents.size(); ++k)
    u.x.block(act_row + 2 * u.agents[k], static_cast<Eigen::Index>(k) * n, 2, n) =
        u.act.middleCols(static_cast<Eigen::Index>(k) * n, n);
  const Mat& q = mlp_forward(u.critic[0], u.x, u.critic_cache);
  const double loss = -q.mean() + reg * u.pre.squaredNorm() / static_cast<double>(u.pre.size());
  // Back through the critic to its first layer (dz_0), then to the actions: of dL/dx = W_0^T dz_0
  // only the 2 rows of each agent's own action are needed, for that agent's columns.
  u.dq.setConstant(1, cols, -1.0f / static_cast<float>(cols));
  mlp_backward(u.critic[0], u.x, u.critic_cache, u.dq, nullptr, nullptr);
  const Mat& dz0 = u.critic_cache.dz[0];
  const Mat& w0 = u.critic[0].w[0];
  u.dpre.resize(2, cols);
  for (size_t k = 0; k < u.agents.size(); ++k)
    u.dpre.middleCols(static_cast<Eigen::Index>(k) * n, n).noalias() =
        w0.middleCols(act_row + 2 * u.agents[k], 2).transpose() * dz0.middleCols(static_cast<Eigen::Index>(k) * n, n);
  u.dpre.array() = u.dpre.array() * (1.0f - u.act.array().square()) +
                   (2.0f * reg / static_cast<float>(u.pre.size())) * u.pre.array();
  u.actor_grad.set_zero();
  mlp_backward(u.actor, u.obs, u.actor_cache, u.dpre, &u.actor_grad, nullptr);
  clip_grad_norm_per_tensor(u.actor_grad, clip);
  u.actor_opt[0].step(u.actor, u.actor_grad);
  return loss;
}

void Maddpg::update_targets(Unit& u) {
  const float tau = static_cast<float>(cfg_.tau);
  u.actor_target.polyak_from(u.actor, tau);
  for (size_t c = 0; c < u.critic.size(); ++c) u.critic_target[c].polyak_from(u.critic[c], tau);
}

void Maddpg::update_unit(const ReplayBuffer& buf, const std::vector<int64_t>& idx, bool update_actors, size_t i) {
  Unit& u = units_[i];
  if (u.own_obs_in_critic) {
    build_critic_input(buf, idx, &u, false, act_buf_, u.x);
    build_critic_input(buf, idx, &u, true, next_act_, u.x_next);
  }
  const Mat& x = u.own_obs_in_critic ? u.x : x_joint_;
  const Mat& x_next = u.own_obs_in_critic ? u.x_next : x_joint_next_;
  td_targets(buf, idx, u, x_next);
  unit_losses_[i].critic = update_critics(u, x);
  if (!update_actors) return;
  unit_losses_[i].actor = update_actor(buf, idx, u, x);
  update_targets(u);
}

Maddpg::Losses Maddpg::update(const ReplayBuffer& buf, const std::vector<int64_t>& idx, Rng& rng, ThreadPool& pool) {
  const bool update_actors = rounds_ % cfg_.policy_delay == 0;
  gather_joint_actions(buf, idx);
  target_joint_actions(buf, idx, rng, pool);
  // The critic inputs the units without their own observation share, built once (both at once).
  if (std::any_of(units_.begin(), units_.end(), [](const Unit& u) { return !u.own_obs_in_critic; })) {
    const RoundJob job{this, &buf, &idx, false};
    pool.parallel_for(2, [&job](int64_t next) {
      Maddpg& m = *job.self;
      m.build_critic_input(*job.buf, *job.idx, nullptr, next != 0, next ? m.next_act_ : m.act_buf_,
                           next ? m.x_joint_next_ : m.x_joint_);
    });
  }

  // The units' updates share nothing they write (each reads the batch and the joint actions,
  // and writes its own networks and scratch), so they run in parallel; their losses are summed
  // afterwards in the units' order, so the result is the same whatever the threads.
  const RoundJob job{this, &buf, &idx, update_actors};
  pool.parallel_for(static_cast<int64_t>(units_.size()), [&job](int64_t i) {
    job.self->update_unit(*job.buf, *job.idx, job.update_actors, static_cast<size_t>(i));
  });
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
