#include "dener/core/learn/mappo/mappo_learner.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "dener/core/error.hpp"

namespace dener::core::learn::mappo {
namespace {

UnitShape shape_of(const AgentLayout& layout, const TrainerConfig& cfg, std::vector<int32_t> agents) {
  UnitShape s;
  s.obs_dim = layout.obs_dim[static_cast<size_t>(agents.front())];
  s.own_obs_in_critic = agents.size() > 1;
  s.agents = std::move(agents);
  s.actor = mlp_sizes(s.obs_dim, cfg.hidden, cfg.layers, 2);
  s.critic = mlp_sizes((s.own_obs_in_critic ? s.obs_dim : 0) + layout.state_len, cfg.hidden, cfg.layers, 1);
  return s;
}

// Scales the gradients of one network (its MLP and, for an actor, its log-std) so that their
// global L2 norm is at most max_norm (torch's clip_grad_norm_, as MAPPO). max_norm <= 0: off.
void clip_global_norm(MlpParams& g, Vec* extra, double max_norm) {
  if (!(max_norm > 0.0)) return;
  double sq = 0.0;
  for (const Mat& w : g.w) sq += static_cast<double>(w.squaredNorm());
  for (const Vec& b : g.b) sq += static_cast<double>(b.squaredNorm());
  if (extra) sq += static_cast<double>(extra->squaredNorm());
  const double norm = std::sqrt(sq);
  if (norm <= max_norm) return;
  const float scale = static_cast<float>(max_norm / (norm + 1e-6));
  for (Mat& w : g.w) w *= scale;
  for (Vec& b : g.b) b *= scale;
  if (extra) *extra *= scale;
}

}  // namespace

void VecAdam::step(Vec& p, const Vec& g, int64_t t) {
  const float lr_t = lr * std::sqrt(1.0f - std::pow(beta2, static_cast<float>(t))) /
                     (1.0f - std::pow(beta1, static_cast<float>(t)));
  m = beta1 * m + (1.0f - beta1) * g;
  v = beta2 * v + (1.0f - beta2) * g.cwiseProduct(g);
  p.array() -= lr_t * m.array() / (v.array().sqrt() + eps);
}

std::vector<UnitShape> unit_shapes(const AgentLayout& layout, const TrainerConfig& cfg) {
  std::vector<UnitShape> out;
  const auto team = [&](int32_t from, int32_t to) {
    if (from >= to) return;
    if (cfg.ppo_share) {
      std::vector<int32_t> agents(static_cast<size_t>(to - from));
      std::iota(agents.begin(), agents.end(), from);
      out.push_back(shape_of(layout, cfg, std::move(agents)));
    } else {
      for (int32_t i = from; i < to; ++i) out.push_back(shape_of(layout, cfg, {i}));
    }
  };
  team(0, layout.n_pursuers);
  team(layout.n_pursuers, layout.n_agents);
  return out;
}

MappoLearner::MappoLearner(const AgentLayout& layout, const TrainerConfig& cfg) : layout_(layout), cfg_(cfg) {
  ppo_.clip = cfg.ppo_clip;
  ppo_.entropy_coef = cfg.ppo_entropy_coef;
  ppo_.value_coef = cfg.ppo_value_coef;
  ppo_.huber_delta = cfg.ppo_huber_delta;
  ppo_.clip_value = cfg.ppo_clip_value;
  const Eigen::Index T = cfg.ppo_rollout_length, W = cfg.n_worlds;
  Rng init(derive_seed(cfg.seed, 1));
  for (UnitShape& s : unit_shapes(layout, cfg)) {
    Unit& u = units_.emplace_back();
    u.agents = std::move(s.agents);
    u.obs_dim = s.obs_dim;
    u.critic_dim = s.critic.front();
    u.own_obs_in_critic = s.own_obs_in_critic;
    u.actor = make_mlp(s.actor, init);
    u.actor.w.back() *= 0.01f;  // MAPPO's output gain 0.01: near-zero means at first
    u.critic = make_mlp(s.critic, init);
    u.log_std = Vec::Constant(2, static_cast<float>(cfg.ppo_log_std_init));
    u.actor_opt = Adam(u.actor, static_cast<float>(cfg.ppo_actor_lr));
    u.critic_opt = Adam(u.critic, static_cast<float>(cfg.ppo_critic_lr));
    u.actor_opt.eps = u.critic_opt.eps = 1e-5f;
    u.log_std_opt.lr = static_cast<float>(cfg.ppo_actor_lr);
    const Eigen::Index k = static_cast<Eigen::Index>(u.agents.size()), n = T * W * k;
    u.roll.obs.setZero(u.obs_dim, n);
    u.roll.critic_in.setZero(u.critic_dim, n);
    u.roll.z.setZero(2, n);
    for (auto* v : {&u.roll.logp, &u.roll.value, &u.roll.next_value, &u.roll.reward, &u.roll.adv, &u.roll.target,
                    &u.roll.value_old})
      v->setZero(n);
    u.act_obs.setZero(u.obs_dim, W * k);
    u.next_in.setZero(u.critic_dim, W * k);
    u.actor_grad = zeros_like(u.actor);
    u.critic_grad = zeros_like(u.critic);
    u.log_std_grad = Vec::Zero(2);
    u.perm.resize(static_cast<size_t>(n));
    // The blocks of a minibatch of the largest size, ceil(n / M).
    const Eigen::Index mb = (n + cfg.ppo_minibatches - 1) / cfg.ppo_minibatches;
    for (Eigen::Index b = 0; b < mb; b += kBlockCols) {
      Block& blk = blocks_.emplace_back();
      blk.unit = units_.size() - 1;
      blk.begin = b;
      blk.end = std::min(mb, b + kBlockCols);
      blk.actor_grad = zeros_like(u.actor);
      blk.critic_grad = zeros_like(u.critic);
    }
  }
  terminated_.assign(static_cast<size_t>(T * W), 0);
  ended_.assign(terminated_.size(), 0);
  mb_begin_.assign(units_.size(), 0);
  mb_size_.assign(units_.size(), 0);
  unit_actor_.assign(units_.size(), 0.0);
  unit_value_.assign(units_.size(), 0.0);
}

Eigen::Index MappoLearner::unit_cols(const Unit& u) const {
  return static_cast<Eigen::Index>(cfg_.ppo_rollout_length) * cfg_.n_worlds * static_cast<Eigen::Index>(u.agents.size());
}

double MappoLearner::noise_std(int64_t /*episode*/) const {
  double s = 0.0;
  for (const Unit& u : units_) s += std::exp(static_cast<double>(u.log_std[0])) + std::exp(static_cast<double>(u.log_std[1]));
  return s / static_cast<double>(2 * units_.size());
}

void MappoLearner::act(const double* obs, int32_t n_worlds, ActMode mode, int64_t /*episode*/, Rng& rng,
                       double* actions) {
  const bool keep = mode == ActMode::rollout;
  if (keep && (n_worlds != cfg_.n_worlds || t_ >= cfg_.ppo_rollout_length))
    fail(Errc::state, "MAPPO: a rollout step of " + std::to_string(n_worlds) + " worlds at row " + std::to_string(t_) +
                          " (the rollout holds " + std::to_string(cfg_.ppo_rollout_length) + " steps of " +
                          std::to_string(cfg_.n_worlds) + " worlds)");
  const int32_t stride = layout_.obs_stride, na = layout_.n_agents;
  for (Unit& u : units_) {
    const int32_t k_agents = static_cast<int32_t>(u.agents.size());
    const Eigen::Index cols = static_cast<Eigen::Index>(k_agents) * n_worlds, base = t_ * cols;
    if (!keep && u.act_obs.cols() < cols) u.act_obs.resize(u.obs_dim, cols);
    auto x = keep ? u.roll.obs.middleCols(base, cols) : u.act_obs.leftCols(cols);
    for (int32_t j = 0; j < k_agents; ++j)
      for (int32_t w = 0; w < n_worlds; ++w) {
        const double* o = obs + (static_cast<size_t>(w) * na + u.agents[static_cast<size_t>(j)]) * stride;
        for (int32_t d = 0; d < u.obs_dim; ++d) x(d, j * n_worlds + w) = static_cast<float>(o[d]);
      }
    const Mat& mu = mlp_forward(u.actor, x, u.act_cache);
    const double ls[2] = {u.log_std[0], u.log_std[1]};
    for (int32_t j = 0; j < k_agents; ++j)
      for (int32_t w = 0; w < n_worlds; ++w) {
        const Eigen::Index c = j * n_worlds + w;
        double* a = actions + (static_cast<size_t>(w) * na + u.agents[static_cast<size_t>(j)]) * 2;
        double z[2], m[2];
        for (int32_t d = 0; d < 2; ++d) {
          m[d] = mu(d, c);
          // z is kept in float: the log-probability is that of the z the update will see.
          z[d] = mode == ActMode::deterministic ? m[d] : static_cast<float>(m[d] + std::exp(ls[d]) * rng.normal());
          a[d] = std::tanh(z[d]);
        }
        if (!keep) continue;
        u.roll.z(0, base + c) = static_cast<float>(z[0]);
        u.roll.z(1, base + c) = static_cast<float>(z[1]);
        u.roll.logp[base + c] = static_cast<float>(squashed_log_prob(z, m, ls));
      }
  }
}

void MappoLearner::critic_input(const Unit& u, const VecTransition& st, bool next, Eigen::Ref<Mat> out) const {
  const int32_t W = st.n_worlds, na = layout_.n_agents, stride = layout_.obs_stride, sl = layout_.state_len;
  const double* obs = next ? st.next_obs : st.obs;
  const double* state = next ? st.next_state : st.state;
  for (size_t j = 0; j < u.agents.size(); ++j)
    for (int32_t w = 0; w < W; ++w) {
      float* col = &out(0, static_cast<Eigen::Index>(j) * W + w);
      if (u.own_obs_in_critic) {
        const double* o = obs + (static_cast<size_t>(w) * na + u.agents[j]) * stride;
        for (int32_t d = 0; d < u.obs_dim; ++d) *col++ = static_cast<float>(o[d]);
      }
      // The global state, or every agent's observation (state_len = A obs_stride then).
      const double* s = needs_state() ? state + static_cast<size_t>(w) * sl : obs + static_cast<size_t>(w) * na * stride;
      for (int32_t d = 0; d < sl; ++d) *col++ = static_cast<float>(s[d]);
    }
}

void MappoLearner::store(const VecTransition& st) {
  const int32_t W = cfg_.n_worlds, na = layout_.n_agents;
  if (st.n_worlds != W || t_ >= cfg_.ppo_rollout_length)
    fail(Errc::state, "MAPPO: store of " + std::to_string(st.n_worlds) + " worlds at row " + std::to_string(t_));
  const auto denorm = [this](const Unit& u, float v) {
    return cfg_.ppo_value_norm ? static_cast<float>(u.value_norm.denormalize(v)) : v;
  };
  for (Unit& u : units_) {
    const Eigen::Index cols = static_cast<Eigen::Index>(u.agents.size()) * W, base = t_ * cols;
    auto x = u.roll.critic_in.middleCols(base, cols);
    critic_input(u, st, false, x);
    const Mat& v = mlp_forward(u.critic, x, u.value_cache);
    for (Eigen::Index c = 0; c < cols; ++c) u.roll.value[base + c] = denorm(u, v(0, c));
    critic_input(u, st, true, u.next_in);
    const Mat& vn = mlp_forward(u.critic, u.next_in, u.value_cache);
    for (Eigen::Index c = 0; c < cols; ++c) u.roll.next_value[base + c] = denorm(u, vn(0, c));
    for (size_t j = 0; j < u.agents.size(); ++j)
      for (int32_t w = 0; w < W; ++w)
        u.roll.reward[base + static_cast<Eigen::Index>(j) * W + w] =
            static_cast<float>(st.rewards[static_cast<size_t>(w) * na + u.agents[j]]);
  }
  for (int32_t w = 0; w < W; ++w) {
    const size_t f = static_cast<size_t>(t_) * W + w;
    terminated_[f] = st.terminated[w] ? 1 : 0;
    ended_[f] = (st.terminated[w] || st.truncated[w]) ? 1 : 0;
  }
  ++t_;
}

void MappoLearner::prepare_rollout() {
  const int32_t T = cfg_.ppo_rollout_length, W = cfg_.n_worlds;
  for (Unit& u : units_) {
    Rollout& r = u.roll;
    const int64_t k = static_cast<int64_t>(u.agents.size()), n = unit_cols(u);
    for (int64_t j = 0; j < k; ++j)
      for (int32_t w = 0; w < W; ++w) {
        const int64_t c = j * W + w;
        gae(T, r.reward.data() + c, r.value.data() + c, r.next_value.data() + c, terminated_.data() + w,
            ended_.data() + w, k * W, W, cfg_.ppo_gamma, cfg_.ppo_gae_lambda, r.adv.data() + c, r.target.data() + c);
      }
    if (cfg_.ppo_value_norm) {
      u.value_norm.update(r.target.data(), n);
      for (int64_t c = 0; c < n; ++c) {
        r.target[c] = static_cast<float>(u.value_norm.normalize(r.target[c]));
        r.value_old[c] = static_cast<float>(u.value_norm.normalize(r.value[c]));
      }
    } else {
      r.value_old = r.value;
    }
    double sum = 0.0, sq = 0.0;
    for (int64_t c = 0; c < n; ++c) sum += r.adv[c];
    const double mean = sum / static_cast<double>(n);
    for (int64_t c = 0; c < n; ++c) sq += (r.adv[c] - mean) * (r.adv[c] - mean);
    const double sd = std::sqrt(sq / static_cast<double>(n));
    for (int64_t c = 0; c < n; ++c) r.adv[c] = static_cast<float>((r.adv[c] - mean) / (sd + 1e-5));
  }
}

void MappoLearner::run_block(Block& b, Eigen::Index mb_begin) {
  const Unit& u = units_[b.unit];
  const Eigen::Index s = mb_size_[b.unit];
  if (b.begin >= s) return;
  const Eigen::Index len = std::min(b.end, s) - b.begin;
  b.obs.resize(u.obs_dim, len);
  b.critic_in.resize(u.critic_dim, len);
  b.z.resize(2, len);
  for (auto* v : {&b.logp_old, &b.adv, &b.target, &b.value_old}) v->resize(len);
  for (Eigen::Index i = 0; i < len; ++i) {
    const Eigen::Index c = u.perm[static_cast<size_t>(mb_begin + b.begin + i)];
    b.obs.col(i) = u.roll.obs.col(c);
    b.critic_in.col(i) = u.roll.critic_in.col(c);
    b.z.col(i) = u.roll.z.col(c);
    b.logp_old[i] = u.roll.logp[c];
    b.adv[i] = u.roll.adv[c];
    b.target[i] = u.roll.target[c];
    b.value_old[i] = u.roll.value_old[c];
  }
  const Mat& mu = mlp_forward(u.actor, b.obs, b.actor_cache);
  b.log_std_grad.setZero();
  b.surrogate = surrogate_loss_grad(mu, u.log_std, b.z, b.logp_old.data(), b.adv.data(), s, ppo_.clip, b.dmu,
                                    b.log_std_grad);
  b.actor_grad.set_zero();
  mlp_backward(u.actor, b.obs, b.actor_cache, b.dmu, &b.actor_grad, nullptr);
  const Mat& v = mlp_forward(u.critic, b.critic_in, b.critic_cache);
  b.value = value_loss_grad(v, b.value_old.data(), b.target.data(), s, ppo_, b.dv);
  b.critic_grad.set_zero();
  mlp_backward(u.critic, b.critic_in, b.critic_cache, b.dv, &b.critic_grad, nullptr);
}

void MappoLearner::step_unit(size_t i, int64_t mb_total) {
  Unit& u = units_[i];
  u.actor_grad.set_zero();
  u.critic_grad.set_zero();
  Eigen::Vector2d ls_grad = Eigen::Vector2d::Zero();
  double surrogate = 0.0, value = 0.0;
  for (const Block& b : blocks_) {
    if (b.unit != i || b.begin >= mb_total) continue;
    u.actor_grad.add(b.actor_grad);
    u.critic_grad.add(b.critic_grad);
    ls_grad += b.log_std_grad;
    surrogate += b.surrogate;
    value += b.value;
  }
  // The entropy bonus -c H(log_std), H the same for every sample: dH/dlog_std_d = 1.
  const double ls[2] = {u.log_std[0], u.log_std[1]};
  ls_grad.array() -= cfg_.ppo_entropy_coef;
  unit_actor_[i] += surrogate - cfg_.ppo_entropy_coef * gaussian_entropy(ls);
  unit_value_[i] += value;
  u.log_std_grad = ls_grad.cast<float>();
  clip_global_norm(u.actor_grad, &u.log_std_grad, cfg_.ppo_max_grad_norm);
  clip_global_norm(u.critic_grad, nullptr, cfg_.ppo_max_grad_norm);
  u.actor_opt.step(u.actor, u.actor_grad);
  u.log_std_opt.step(u.log_std, u.log_std_grad, u.actor_opt.t);
  u.critic_opt.step(u.critic, u.critic_grad);
}

void MappoLearner::update(Rng& rng, ThreadPool& pool) {
  if (!update_ready()) fail(Errc::state, "MAPPO: update before the rollout is full");
  if (epoch_ == 0) prepare_rollout();
  // One permutation per unit, in the units' order (Fisher-Yates, draws from the last position).
  for (Unit& u : units_) {
    std::iota(u.perm.begin(), u.perm.end(), int64_t{0});
    for (size_t p = u.perm.size(); p-- > 1;) std::swap(u.perm[p], u.perm[rng.next_u64() % (p + 1)]);
  }
  std::fill(unit_actor_.begin(), unit_actor_.end(), 0.0);
  std::fill(unit_value_.begin(), unit_value_.end(), 0.0);
  const int64_t M = cfg_.ppo_minibatches;
  for (int64_t m = 0; m < M; ++m) {
    for (size_t i = 0; i < units_.size(); ++i) {
      const int64_t n = unit_cols(units_[i]);
      mb_begin_[i] = m * n / M;
      mb_size_[i] = (m + 1) * n / M - mb_begin_[i];
    }
    // Blocks write only their own scratch and gradients; units step on their own networks.
    pool.parallel_for(static_cast<int64_t>(blocks_.size()), [this](int64_t b) {
      Block& blk = blocks_[static_cast<size_t>(b)];
      run_block(blk, mb_begin_[blk.unit]);
    });
    pool.parallel_for(static_cast<int64_t>(units_.size()),
                      [this](int64_t i) { step_unit(static_cast<size_t>(i), mb_size_[static_cast<size_t>(i)]); });
  }
  Losses l;
  for (size_t i = 0; i < units_.size(); ++i) {
    l.actor += unit_actor_[i];
    l.critic += unit_value_[i];
  }
  const double d = static_cast<double>(M) * static_cast<double>(units_.size());
  last_ = Losses{l.critic / d, l.actor / d};
  ++rounds_;
  if (++epoch_ == cfg_.ppo_epochs) epoch_ = t_ = 0;
}

LearnerProgress MappoLearner::progress() const {
  return LearnerProgress{static_cast<int64_t>(t_) * cfg_.n_worlds, rounds_, last_};
}

void MappoLearner::restore_progress(const LearnerProgress& p) {
  const int64_t W = cfg_.n_worlds, full = int64_t{cfg_.ppo_rollout_length} * W;
  // With the rollout loaded its cursor must be the counters'; without it the rollout restarts
  // (learner.hpp), from counters that the schedule can have made.
  const bool ok = rollout_loaded_ ? p.since_update == t_ * W : p.since_update >= 0 && p.since_update <= full && p.since_update % W == 0;
  if (!ok)
    fail(Errc::format, "tensor 'trainer.counters' since_update = " + std::to_string(p.since_update) +
                           (rollout_loaded_ ? " is not the rollout's " + std::to_string(t_ * W) + " transitions"
                                            : " is not a multiple of n_worlds in [0, ppo_rollout_length x n_worlds]"));
  rounds_ = p.rounds;
  last_ = p.losses;
}

}  // namespace dener::core::learn::mappo
