// MADDPG's update (core/learn/maddpg/maddpg.hpp) and the replay buffer (maddpg/replay.hpp),
// checked against an independent double-precision evaluation written here of what the update is
// documented to compute: the TD loss of every critic (global state or concatenated observations,
// plus all actions, plus the own observation with parameter sharing; min of twin targets), and
// the actor loss -mean Q(s, a_1 .. mu(o_i) .. a_n) + reg mean(pre^2), whose finite-difference
// gradient the first Adam step must follow. Also: policy_delay, target smoothing, and that an
// update reads only the sampled rows of the buffer.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <ostream>
#include <set>
#include <vector>

#include "dener/core/error.hpp"
#include "dener/core/learn/maddpg/maddpg.hpp"
#include "dener/core/learn/maddpg/replay.hpp"
#include "dener/core/rng.hpp"

namespace {

using dener::core::Errc;
using dener::core::Error;
using dener::core::Rng;
using namespace dener::core::learn;
using namespace dener::core::learn::maddpg;

using MatD = Eigen::MatrixXd;
using VecD = Eigen::VectorXd;

// The rounds of these tests run on two threads, the parallel path (units updated at once);
// MaddpgThreads checks that 1, 2 and 3 threads give the same bits.
dener::core::ThreadPool& pool() {
  static dener::core::ThreadPool p(2);
  return p;
}

// ---------------------------------------------------------------------------------------------
// A hand-made world layout and a buffer of random transitions.

struct Scene {
  AgentLayout layout;
  ReplayShape shape;
  int32_t n_obstacles = 0;
};

// Pursuers see `pursuer_obs` values, evaders `evader_obs`; rows are padded to the larger.
Scene make_setup(int32_t n_pursuers, int32_t n_evaders, int32_t pursuer_obs, int32_t evader_obs, bool state_critic,
                 int32_t n_obstacles = 1) {
  Scene s;
  AgentLayout& l = s.layout;
  l.n_agents = n_pursuers + n_evaders;
  l.n_pursuers = n_pursuers;
  l.obs_stride = std::max(pursuer_obs, evader_obs);
  for (int32_t i = 0; i < l.n_agents; ++i) l.obs_dim.push_back(i < n_pursuers ? pursuer_obs : evader_obs);
  l.state_len = state_critic ? 4 * l.n_agents + 2 * n_obstacles : l.n_agents * l.obs_stride;
  s.shape = ReplayShape{l.n_agents * l.obs_stride, 2 * l.n_agents, l.n_agents, state_critic ? l.state_len : 0};
  s.n_obstacles = n_obstacles;
  return s;
}

TrainerConfig small_config() {
  TrainerConfig c;
  c.hidden = 8;
  c.layers = 2;
  c.batch_size = 32;
  c.replay_capacity = 1000;
  return c;
}

// One random transition. Rewards depend smoothly on the state so that a critic can fit them.
void add_random(ReplayBuffer& buf, Rng& rng, bool done = false, bool nan = false) {
  const ReplayShape& s = buf.shape();
  auto draw = [&](int32_t n) {
    std::vector<double> v(static_cast<size_t>(n));
    for (double& x : v) x = nan ? std::numeric_limits<double>::quiet_NaN() : rng.uniform(-1.0, 1.0);
    return v;
  };
  const auto obs = draw(s.obs_len), next_obs = draw(s.obs_len), act = draw(s.act_len);
  const auto state = draw(std::max(s.state_len, 1)), next_state = draw(std::max(s.state_len, 1));
  std::vector<double> rew(static_cast<size_t>(s.rew_len));
  for (size_t i = 0; i < rew.size(); ++i)
    rew[i] = nan ? std::numeric_limits<double>::quiet_NaN() : obs[0] - 0.5 * act[2 * i] + 0.1 * rng.uniform(-1.0, 1.0);
  buf.add(obs.data(), act.data(), rew.data(), next_obs.data(), s.state_len ? state.data() : nullptr,
          s.state_len ? next_state.data() : nullptr, done);
}

void fill(ReplayBuffer& buf, Rng& rng, int64_t n) {
  for (int64_t k = 0; k < n; ++k) add_random(buf, rng, k % 7 == 3);
}

// ---------------------------------------------------------------------------------------------
// The independent double-precision reference.

struct MlpD {
  std::vector<MatD> w;
  std::vector<VecD> b;
};

MlpD to_double(const MlpParams& p) {
  MlpD d;
  for (size_t l = 0; l < p.w.size(); ++l) {
    d.w.push_back(p.w[l].cast<double>());
    d.b.push_back(p.b[l].cast<double>());
  }
  return d;
}

// Hidden ReLU, linear output; appends the sign pattern of the hidden pre-activations.
VecD forward_d(const MlpD& p, const VecD& x, std::vector<uint8_t>* pattern = nullptr) {
  VecD h = x;
  for (size_t l = 0; l < p.w.size(); ++l) {
    VecD z = p.w[l] * h + p.b[l];
    if (l + 1 < p.w.size()) {
      if (pattern)
        for (Eigen::Index k = 0; k < z.size(); ++k) pattern->push_back(z[k] > 0.0 ? 1 : 0);
      h = z.cwiseMax(0.0);
    } else {
      h = z;
    }
  }
  return h;
}

int32_t unit_of(const Maddpg& m, int32_t agent) {
  for (size_t u = 0; u < m.units().size(); ++u)
    for (int32_t a : m.units()[u].agents)
      if (a == agent) return static_cast<int32_t>(u);
  return -1;
}

VecD own_obs(const Maddpg& m, const ReplayBuffer& buf, int64_t t, int32_t agent, bool next) {
  const float* o = (next ? buf.next_obs(t) : buf.obs(t)) + static_cast<size_t>(agent) * m.layout().obs_stride;
  VecD v(m.layout().obs_dim[static_cast<size_t>(agent)]);
  for (Eigen::Index d = 0; d < v.size(); ++d) v[d] = o[d];
  return v;
}

// Critic input of agent `agent` (of unit u) for transition t with joint actions `joint`:
// [own observation if shared] [global state, or every agent's padded observation row] [actions].
VecD critic_input(const Maddpg& m, const Unit& u, const ReplayBuffer& buf, int64_t t, int32_t agent, bool next,
                  const VecD& joint) {
  const AgentLayout& l = m.layout();
  std::vector<double> x;
  if (u.own_obs_in_critic) {
    const VecD o = own_obs(m, buf, t, agent, next);
    x.insert(x.end(), o.data(), o.data() + o.size());
  }
  if (buf.shape().state_len > 0) {
    const float* s = next ? buf.next_state(t) : buf.state(t);
    x.insert(x.end(), s, s + l.state_len);
  } else {
    const float* o = next ? buf.next_obs(t) : buf.obs(t);
    x.insert(x.end(), o, o + static_cast<size_t>(l.n_agents) * l.obs_stride);
  }
  x.insert(x.end(), joint.data(), joint.data() + joint.size());
  return Eigen::Map<const VecD>(x.data(), static_cast<Eigen::Index>(x.size()));
}

VecD stored_actions(const ReplayBuffer& buf, int64_t t) {
  VecD a(buf.shape().act_len);
  for (Eigen::Index d = 0; d < a.size(); ++d) a[d] = buf.act(t)[d];
  return a;
}

// Every agent's target action tanh(mu'_unit(o'_j)) (no target noise).
VecD target_actions(const Maddpg& m, const ReplayBuffer& buf, int64_t t) {
  VecD a(2 * m.layout().n_agents);
  for (int32_t j = 0; j < m.layout().n_agents; ++j) {
    const Unit& u = m.units()[static_cast<size_t>(unit_of(m, j))];
    const VecD pre = forward_d(to_double(u.actor_target), own_obs(m, buf, t, j, true));
    a[2 * j] = std::tanh(pre[0]);
    a[2 * j + 1] = std::tanh(pre[1]);
  }
  return a;
}

// The documented TD loss of every unit's first critic, mean over units.
double expected_critic_loss(const Maddpg& m, const ReplayBuffer& buf, const std::vector<int64_t>& idx, double gamma) {
  double total = 0.0;
  for (const Unit& u : m.units()) {
    const MlpD q = to_double(u.critic[0]);
    std::vector<MlpD> qt;
    for (const MlpParams& c : u.critic_target) qt.push_back(to_double(c));
    double sum = 0.0;
    int64_t cols = 0;
    for (int32_t agent : u.agents)
      for (int64_t t : idx) {
        const VecD x_next = critic_input(m, u, buf, t, agent, true, target_actions(m, buf, t));
        double q_next = std::numeric_limits<double>::infinity();
        for (const MlpD& c : qt) q_next = std::min(q_next, forward_d(c, x_next)[0]);
        const double y = buf.rew(t)[agent] + gamma * (1.0 - buf.done(t)) * q_next;
        const double qv = forward_d(q, critic_input(m, u, buf, t, agent, false, stored_actions(buf, t)))[0];
        sum += (qv - y) * (qv - y);
        ++cols;
      }
    total += sum / static_cast<double>(cols);
  }
  return total / static_cast<double>(m.units().size());
}

// The documented actor loss of unit u with actor `actor` and critic `critic`:
// -mean Q(s, a with a_agent = tanh(mu(o_agent))) + reg * mean(pre^2).
double actor_loss_d(const Maddpg& m, const Unit& u, const MlpD& actor, const MlpD& critic, const ReplayBuffer& buf,
                    const std::vector<int64_t>& idx, double reg, std::vector<uint8_t>* pattern = nullptr) {
  double q_sum = 0.0, pre_sq = 0.0;
  int64_t cols = 0;
  for (int32_t agent : u.agents)
    for (int64_t t : idx) {
      const VecD pre = forward_d(actor, own_obs(m, buf, t, agent, false), pattern);
      VecD joint = stored_actions(buf, t);
      joint[2 * agent] = std::tanh(pre[0]);
      joint[2 * agent + 1] = std::tanh(pre[1]);
      q_sum += forward_d(critic, critic_input(m, u, buf, t, agent, false, joint), pattern)[0];
      pre_sq += pre.squaredNorm();
      ++cols;
    }
  return -q_sum / static_cast<double>(cols) + reg * pre_sq / static_cast<double>(2 * cols);
}

std::vector<int64_t> sample(const ReplayBuffer& buf, uint64_t seed, int32_t n) {
  Rng rng(seed);
  std::vector<int64_t> idx;
  buf.sample(rng, n, idx);
  return idx;
}

bool same(const MlpParams& a, const MlpParams& b) {
  for (size_t l = 0; l < a.w.size(); ++l)
    if (a.w[l] != b.w[l] || a.b[l] != b.b[l]) return false;
  return true;
}

// ---------------------------------------------------------------------------------------------

struct Variant {
  const char* name;
  bool state_critic;
  bool share;
  bool twin;
  double gamma;
  friend void PrintTo(const Variant& v, std::ostream* os) { *os << v.name; }
};

// Every variant of the round: critic on the state or the observations, sharing, twin critics.
std::vector<Variant> variants() {
  return {Variant{"state", true, false, false, 0.95}, Variant{"obs", false, false, false, 0.95},
          Variant{"shared", true, true, false, 0.95}, Variant{"shared_obs_twin", false, true, true, 0.9},
          Variant{"twin", true, false, true, 0.95}};
}
std::string variant_name(const ::testing::TestParamInfo<Variant>& p) { return p.param.name; }

TrainerConfig config_of(const Variant& v) {
  TrainerConfig cfg = small_config();
  cfg.share_pursuers = v.share;
  cfg.twin_critics = v.twin;
  cfg.gamma = v.gamma;
  return cfg;
}

class MaddpgLosses : public ::testing::TestWithParam<Variant> {};

// The losses update() reports are the documented TD and actor losses, computed here from the
// networks before (critic) and between (actor: after the critic step) the round.
TEST_P(MaddpgLosses, MatchIndependentComputation) {
  const Variant v = GetParam();
  const Scene s = make_setup(3, 1, 5, 3, v.state_critic);
  TrainerConfig cfg = config_of(v);
  Rng init(7);
  Maddpg m(s.layout, cfg, init);
  ReplayBuffer buf(cfg.replay_capacity, s.shape);
  Rng data(8);
  fill(buf, data, 300);
  Rng noise(9);
  for (int round = 0; round < 3; ++round) {
    const auto idx = sample(buf, 100 + round, cfg.batch_size);
    const double want_critic = expected_critic_loss(m, buf, idx, cfg.gamma);
    std::vector<MlpParams> actors;
    for (const Unit& u : m.units()) actors.push_back(u.actor);
    const Maddpg::Losses got = m.update(buf, idx, noise, pool());
    EXPECT_NEAR(got.critic, want_critic, 1e-4 * std::abs(want_critic) + 1e-6) << v.name << " round " << round;
    double want_actor = 0.0;
    for (size_t u = 0; u < m.units().size(); ++u)
      want_actor += actor_loss_d(m, m.units()[u], to_double(actors[u]), to_double(m.units()[u].critic[0]), buf, idx,
                                 cfg.actor_reg);
    want_actor /= static_cast<double>(m.units().size());
    EXPECT_NEAR(got.actor, want_actor, 1e-4 * std::abs(want_actor) + 1e-6) << v.name << " round " << round;
  }
  EXPECT_EQ(m.rounds(), 3);
}

INSTANTIATE_TEST_SUITE_P(Variants, MaddpgLosses, ::testing::ValuesIn(variants()), variant_name);

// ---------------------------------------------------------------------------------------------
// The round's gradients against the plain formulation: per transition, in double, with the
// critic's input copied and the agent's action replaced (not the round's blocks of columns and
// rank-2 correction of the shared input), and summed over the whole batch at once.

// Adds dy^T d mlp(x) / d params into g (same shapes as p); returns dL/dx.
VecD backprop_d(const MlpD& p, const VecD& x, const VecD& dy, MlpD& g) {
  std::vector<VecD> in{x}, z;
  for (size_t l = 0; l < p.w.size(); ++l) {
    z.push_back(p.w[l] * in.back() + p.b[l]);
    if (l + 1 < p.w.size()) in.push_back(z.back().cwiseMax(0.0));
  }
  VecD d = dy;
  for (size_t l = p.w.size(); l-- > 0;) {
    g.w[l] += d * in[l].transpose();
    g.b[l] += d;
    d = p.w[l].transpose() * d;
    if (l > 0) d = d.cwiseProduct((z[l - 1].array() > 0.0).cast<double>().matrix());
  }
  return d;
}

MlpD zeros_d(const MlpD& p) {
  MlpD g = p;
  for (auto& w : g.w) w.setZero();
  for (auto& b : g.b) b.setZero();
  return g;
}

// Every entry of got within 1e-4 of the tensor's largest reference entry (float sums of a few
// hundred columns against double).
void expect_grads_near(const MlpParams& got, const MlpD& want, const std::string& what) {
  for (size_t l = 0; l < want.w.size(); ++l)
    for (int kind = 0; kind < 2; ++kind) {
      const MatD w = kind == 0 ? want.w[l] : MatD(want.b[l]);
      const MatD g = kind == 0 ? got.w[l].cast<double>() : MatD(got.b[l].cast<double>());
      const double tol = 1e-4 * w.cwiseAbs().maxCoeff() + 1e-7;
      ASSERT_EQ(g.size(), w.size());
      for (Eigen::Index k = 0; k < w.size(); ++k)
        ASSERT_NEAR(g.data()[k], w.data()[k], tol) << what << " layer " << l << (kind ? " b" : " w") << " entry " << k;
    }
}

class MaddpgRound : public ::testing::TestWithParam<Variant> {};

// One round on a batch of 300 (more than one block of columns per unit, blocks that straddle
// two agents of a shared unit): each critic's gradient of its TD loss from the networks before
// the round, and the actor's gradient through the stepped critic, as the round summed them.
TEST_P(MaddpgRound, GradientsMatchThePlainFormulation) {
  const Variant v = GetParam();
  const Scene s = make_setup(3, 1, 5, 3, v.state_critic);
  TrainerConfig cfg = config_of(v);
  cfg.batch_size = 300;
  cfg.grad_clip = 0.0;  // the raw sums
  Rng init(31);
  Maddpg m(s.layout, cfg, init);
  ReplayBuffer buf(cfg.replay_capacity, s.shape);
  Rng data(32);
  fill(buf, data, 500);
  Rng noise(33);
  m.update(buf, sample(buf, 34, cfg.batch_size), noise, pool());  // networks away from their init
  const auto idx = sample(buf, 35, cfg.batch_size);
  std::vector<Unit> before = m.units();
  m.update(buf, idx, noise, pool());

  for (size_t ui = 0; ui < m.units().size(); ++ui) {
    const Unit& u = m.units()[ui];
    const Unit& b = before[ui];
    const double cols = static_cast<double>(u.agents.size() * idx.size());
    std::vector<MlpD> critic_grad;
    for (const MlpParams& c : b.critic) critic_grad.push_back(zeros_d(to_double(c)));
    const MlpD critic_after = to_double(u.critic[0]), actor_before = to_double(b.actor);
    MlpD actor_grad = zeros_d(actor_before), unused = zeros_d(critic_after);
    for (int32_t agent : u.agents)
      for (int64_t t : idx) {
        // Critics: d/dtheta of mean (Q_c(x) - y)^2, y from the targets before the round.
        VecD target_joint(2 * s.layout.n_agents);
        for (int32_t j = 0; j < s.layout.n_agents; ++j) {
          const Unit& owner = before[static_cast<size_t>(unit_of(m, j))];
          const VecD pre = forward_d(to_double(owner.actor_target), own_obs(m, buf, t, j, true));
          target_joint[2 * j] = std::tanh(pre[0]);
          target_joint[2 * j + 1] = std::tanh(pre[1]);
        }
        const VecD x_next = critic_input(m, b, buf, t, agent, true, target_joint);
        double q_next = std::numeric_limits<double>::infinity();
        for (const MlpParams& c : b.critic_target) q_next = std::min(q_next, forward_d(to_double(c), x_next)[0]);
        const double y = buf.rew(t)[agent] + cfg.gamma * (1.0 - buf.done(t)) * q_next;
        const VecD x = critic_input(m, b, buf, t, agent, false, stored_actions(buf, t));
        for (size_t c = 0; c < b.critic.size(); ++c) {
          const MlpD q = to_double(b.critic[c]);
          const VecD dy = VecD::Constant(1, 2.0 * (forward_d(q, x)[0] - y) / cols);
          backprop_d(q, x, dy, critic_grad[c]);
        }
        // Actor: d/dtheta of -mean Q_0'(x with a_agent = tanh(mu(o))) + reg mean(pre^2).
        const VecD o = own_obs(m, buf, t, agent, false);
        const VecD pre = forward_d(actor_before, o);
        VecD joint = stored_actions(buf, t);
        const Eigen::Index act_row = x.size() - 2 * s.layout.n_agents + 2 * agent;
        joint[2 * agent] = std::tanh(pre[0]);
        joint[2 * agent + 1] = std::tanh(pre[1]);
        const VecD dx = backprop_d(critic_after, critic_input(m, b, buf, t, agent, false, joint),
                                   VecD::Constant(1, -1.0 / cols), unused);
        VecD dpre(2);
        for (int d = 0; d < 2; ++d)
          dpre[d] = dx[act_row + d] * (1.0 - joint[2 * agent + d] * joint[2 * agent + d]) +
                    cfg.actor_reg * 2.0 * pre[d] / (2.0 * cols);
        backprop_d(actor_before, o, dpre, actor_grad);
      }
    for (size_t c = 0; c < b.critic.size(); ++c)
      expect_grads_near(u.critic_grad[c], critic_grad[c], std::string(v.name) + " unit " + std::to_string(ui) + " critic");
    expect_grads_near(u.actor_grad, actor_grad, std::string(v.name) + " unit " + std::to_string(ui) + " actor");
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, MaddpgRound, ::testing::ValuesIn(variants()), variant_name);

// The first Adam step moves every actor parameter by lr against the sign of dJ/dtheta (Adam's
// first step is sign descent), with dJ/dtheta from central differences of the actor loss in
// double; and the loss then drops by about lr * sum |dJ/dtheta|.
void check_actor_step(bool share) {
  const Scene s = make_setup(2, 1, 5, 3, true);
  TrainerConfig cfg = small_config();
  cfg.share_pursuers = share;
  cfg.actor_lr = 1e-4;
  cfg.batch_size = 64;
  Rng init(17);
  Maddpg m(s.layout, cfg, init);
  ReplayBuffer buf(cfg.replay_capacity, s.shape);
  Rng data(18);
  fill(buf, data, 400);
  const auto idx = sample(buf, 5, cfg.batch_size);
  std::vector<MlpParams> before;
  for (const Unit& u : m.units()) before.push_back(u.actor);
  Rng noise(1);
  m.update(buf, idx, noise, pool());

  int checked = 0;
  for (size_t ui = 0; ui < m.units().size(); ++ui) {
    const Unit& u = m.units()[ui];
    const MlpD critic = to_double(u.critic[0]);  // the actor step uses the critic after its step
    MlpD actor = to_double(before[ui]);
    const double j0 = actor_loss_d(m, u, actor, critic, buf, idx, cfg.actor_reg);
    double predicted_drop = 0.0;
    for (size_t l = 0; l < actor.w.size(); ++l) {
      for (int kind = 0; kind < 2; ++kind) {
        double* data_ptr = kind == 0 ? actor.w[l].data() : actor.b[l].data();
        const Eigen::Index n = kind == 0 ? actor.w[l].size() : actor.b[l].size();
        const float* after = kind == 0 ? u.actor.w[l].data() : u.actor.b[l].data();
        const float* prior = kind == 0 ? before[ui].w[l].data() : before[ui].b[l].data();
        std::vector<double> grad(static_cast<size_t>(n), 0.0);
        std::vector<bool> smooth(static_cast<size_t>(n), false);
        double gmax = 0.0;
        for (Eigen::Index k = 0; k < n; ++k) {
          const double keep = data_ptr[k], eps = 1e-6;
          std::vector<uint8_t> pp, pm;
          data_ptr[k] = keep + eps;
          const double jp = actor_loss_d(m, u, actor, critic, buf, idx, cfg.actor_reg, &pp);
          data_ptr[k] = keep - eps;
          const double jm = actor_loss_d(m, u, actor, critic, buf, idx, cfg.actor_reg, &pm);
          data_ptr[k] = keep;
          smooth[static_cast<size_t>(k)] = pp == pm;
          grad[static_cast<size_t>(k)] = (jp - jm) / (2 * eps);
          if (smooth[static_cast<size_t>(k)]) gmax = std::max(gmax, std::abs(grad[static_cast<size_t>(k)]));
        }
        for (Eigen::Index k = 0; k < n; ++k) {
          const double g = grad[static_cast<size_t>(k)];
          const double step = static_cast<double>(after[k]) - static_cast<double>(prior[k]);
          predicted_drop += std::abs(g) * std::abs(step);
          if (!smooth[static_cast<size_t>(k)] || std::abs(g) < 1e-2 * gmax || std::abs(g) < 1e-5) continue;
          // -lr sign(g), up to float rounding of the parameter (|p| ~ 1: ulp ~ 1e-7).
          EXPECT_NEAR(step, -cfg.actor_lr * (g > 0 ? 1.0 : -1.0), 0.05 * cfg.actor_lr)
              << "unit " << ui << " layer " << l << (kind ? " b" : " w") << " entry " << k << " dJ/dp " << g;
          ++checked;
        }
      }
    }
    const double j1 = actor_loss_d(m, u, to_double(u.actor), critic, buf, idx, cfg.actor_reg);
    EXPECT_LT(j1, j0) << "unit " << ui << ": the actor step must lower the actor loss";
    EXPECT_NEAR(j0 - j1, predicted_drop, 0.2 * predicted_drop) << "unit " << ui;
  }
  EXPECT_GT(checked, 100);
}

TEST(MaddpgActor, FirstStepFollowsFiniteDifferenceGradient) { check_actor_step(false); }
TEST(MaddpgActor, FirstStepFollowsFiniteDifferenceGradientShared) { check_actor_step(true); }

// With gamma = 0 the TD target is the stored reward, fixed: repeated rounds on one batch fit it.
TEST(MaddpgCritic, LossDecreasesOnAFixedBatchWithAFixedTarget) {
  const Scene s = make_setup(2, 1, 4, 4, true);
  TrainerConfig cfg = small_config();
  cfg.gamma = 0.0;
  cfg.hidden = 32;
  cfg.critic_lr = 3e-3;
  Rng init(3);
  Maddpg m(s.layout, cfg, init);
  ReplayBuffer buf(cfg.replay_capacity, s.shape);
  Rng data(4);
  fill(buf, data, 64);
  const auto idx = sample(buf, 6, 64);
  Rng noise(0);
  std::vector<double> losses;
  for (int r = 0; r < 300; ++r) losses.push_back(m.update(buf, idx, noise, pool()).critic);
  // The reported loss of round r is the loss before round r's step: check it independently at
  // the end, then that it fell.
  const double final_loss = expected_critic_loss(m, buf, idx, 0.0);
  EXPECT_LT(final_loss, 0.1 * losses.front()) << "first " << losses.front() << ", last " << losses.back();
  double early = 0.0, late = 0.0;
  for (int r = 0; r < 20; ++r) early += losses[static_cast<size_t>(r)];
  for (int r = 280; r < 300; ++r) late += losses[static_cast<size_t>(r)];
  EXPECT_LT(late, 0.2 * early);
}

TEST(MaddpgLayout, SharingMakesOnePursuerUnitWhoseCriticSeesTheOwnObservation) {
  const Scene s = make_setup(3, 1, 5, 3, true, 2);
  const int32_t state_len = 4 * 4 + 2 * 2;
  ASSERT_EQ(s.layout.state_len, state_len);
  TrainerConfig cfg = small_config();
  {
    Rng init(1);
    const Maddpg m(s.layout, cfg, init);
    ASSERT_EQ(m.units().size(), 4u);
    for (int32_t i = 0; i < 4; ++i) {
      const Unit& u = m.units()[static_cast<size_t>(i)];
      EXPECT_EQ(u.agents, std::vector<int32_t>{i});
      EXPECT_FALSE(u.own_obs_in_critic);
      EXPECT_EQ(m.critic_dim(u), state_len + 2 * 4);
      EXPECT_EQ(u.critic[0].in_dim(), m.critic_dim(u));
      EXPECT_EQ(u.actor.in_dim(), i < 3 ? 5 : 3);
      EXPECT_EQ(u.actor.out_dim(), 2);
      EXPECT_EQ(u.critic.size(), 1u);
      EXPECT_EQ(u.actor_opt.size(), 1u);
    }
    // Separate units start from different weights (one init stream, drawn in turn).
    EXPECT_FALSE(same(m.units()[0].actor, m.units()[1].actor));
    // Targets start as copies.
    EXPECT_TRUE(same(m.units()[0].actor, m.units()[0].actor_target));
    EXPECT_TRUE(same(m.units()[0].critic[0], m.units()[0].critic_target[0]));
  }
  cfg.share_pursuers = true;
  cfg.twin_critics = true;
  Rng init(1);
  const Maddpg m(s.layout, cfg, init);
  ASSERT_EQ(m.units().size(), 2u);
  const Unit& p = m.units()[0];
  EXPECT_EQ(p.agents, (std::vector<int32_t>{0, 1, 2}));
  EXPECT_TRUE(p.own_obs_in_critic);
  EXPECT_EQ(p.obs_dim, 5);
  EXPECT_EQ(m.critic_dim(p), 5 + state_len + 2 * 4);
  ASSERT_EQ(p.critic.size(), 2u);
  EXPECT_EQ(p.critic[0].in_dim(), m.critic_dim(p));
  EXPECT_EQ(p.critic[1].in_dim(), m.critic_dim(p));
  EXPECT_FALSE(same(p.critic[0], p.critic[1])) << "twin critics start from different weights";
  EXPECT_EQ(p.critic_opt.size(), 2u);
  const Unit& e = m.units()[1];
  EXPECT_EQ(e.agents, std::vector<int32_t>{3});
  EXPECT_FALSE(e.own_obs_in_critic);
  EXPECT_EQ(m.critic_dim(e), state_len + 2 * 4);
  EXPECT_EQ(e.actor.in_dim(), 3);
}

// policy_delay d: actors and every target network move only on rounds r with r % d == 0;
// critics move every round.
TEST(MaddpgTd3, PolicyDelayFreezesActorsAndTargetsOnOffRounds) {
  const Scene s = make_setup(2, 1, 4, 4, true);
  TrainerConfig cfg = small_config();
  cfg.policy_delay = 3;
  cfg.twin_critics = true;
  Rng init(2);
  Maddpg m(s.layout, cfg, init);
  ReplayBuffer buf(cfg.replay_capacity, s.shape);
  Rng data(3);
  fill(buf, data, 200);
  Rng noise(4);
  double last_actor_loss = 0.0;
  for (int r = 0; r < 7; ++r) {
    std::vector<Unit> before(m.units().begin(), m.units().end());
    const auto idx = sample(buf, 50 + r, cfg.batch_size);
    const Maddpg::Losses losses = m.update(buf, idx, noise, pool());
    EXPECT_EQ(m.rounds(), r + 1);
    const bool actor_round = r % 3 == 0;
    for (size_t u = 0; u < m.units().size(); ++u) {
      const Unit& now = m.units()[u];
      const Unit& was = before[u];
      EXPECT_EQ(same(now.actor, was.actor), !actor_round) << "round " << r << " unit " << u;
      EXPECT_EQ(same(now.actor_target, was.actor_target), !actor_round) << "round " << r;
      for (size_t c = 0; c < 2; ++c) {
        EXPECT_FALSE(same(now.critic[c], was.critic[c])) << "critics learn every round";
        EXPECT_EQ(same(now.critic_target[c], was.critic_target[c]), !actor_round) << "round " << r;
        EXPECT_EQ(now.critic_opt[c].t, r + 1);
      }
      EXPECT_EQ(now.actor_opt[0].t, r / 3 + 1);
    }
    if (actor_round)
      last_actor_loss = losses.actor;
    else
      EXPECT_EQ(losses.actor, last_actor_loss) << "off rounds report the last actor loss";
  }
}

// Target smoothing draws 2 normals per agent action of the batch (Box-Muller: 2 uniforms
// each) from the given generator and nothing otherwise; with a zero clip the noise vanishes and
// the round is bit-identical to one without smoothing.
TEST(MaddpgTd3, TargetSmoothingNoiseDrawsAndClip) {
  const Scene s = make_setup(2, 1, 4, 4, true);
  ReplayBuffer buf(1000, s.shape);
  Rng data(3);
  fill(buf, data, 200);
  const auto idx = sample(buf, 77, 32);
  auto run = [&](double target_noise, double clip, Rng& noise) {
    TrainerConfig cfg = small_config();
    cfg.target_noise = target_noise;
    cfg.target_noise_clip = clip;
    Rng init(5);
    auto m = std::make_unique<Maddpg>(s.layout, cfg, init);
    const Maddpg::Losses l = m->update(buf, idx, noise, pool());
    return std::make_pair(std::move(m), l);
  };
  Rng quiet(1000), clipped(1000), noisy(1000);
  auto [m0, l0] = run(0.0, 0.5, quiet);
  EXPECT_EQ(quiet.state(), Rng(1000).state()) << "no smoothing: the generator is untouched";
  auto [m1, l1] = run(0.3, 0.0, clipped);
  Rng counted(1000);
  for (int k = 0; k < 2 * 2 * 3 * 32; ++k) counted.next_u64();  // 2 dims x 2 uniforms x 3 agents x 32
  EXPECT_EQ(clipped.state(), counted.state());
  EXPECT_EQ(l1.critic, l0.critic);
  for (size_t u = 0; u < m0->units().size(); ++u) EXPECT_TRUE(same(m0->units()[u].critic[0], m1->units()[u].critic[0]));
  auto [m2, l2] = run(0.3, 0.5, noisy);
  EXPECT_NE(l2.critic, l0.critic) << "smoothing noise changes the TD target";
  EXPECT_TRUE(std::isfinite(l2.critic));
}

// An update reads only the sampled rows: a large buffer whose other rows are NaN gives exactly
// the result of a buffer holding just the batch. So the round's cost cannot depend on the fill.
TEST(MaddpgUpdate, ReadsOnlyTheSampledRows) {
  const Scene s = make_setup(2, 1, 4, 4, true);
  TrainerConfig cfg = small_config();
  const int32_t batch = 16;
  ReplayBuffer compact(batch, s.shape);
  Rng data(11);
  fill(compact, data, batch);

  ReplayBuffer big(4096, s.shape);
  Rng junk(12);
  std::vector<int64_t> big_idx(batch), compact_idx(batch);
  // Row 100 + 37 b of the big buffer is compact row (b * 5) % batch, repeated rows included.
  int64_t next_copy = 0;
  std::vector<int64_t> where(batch, -1);
  for (int64_t r = 0; r < 4096; ++r) {
    if (r >= 100 && (r - 100) % 37 == 0 && next_copy < batch) {
      const int64_t src = (next_copy * 5) % batch;
      std::vector<double> obs(s.shape.obs_len), nobs(s.shape.obs_len), act(s.shape.act_len), rew(s.shape.rew_len),
          st(s.shape.state_len), nst(s.shape.state_len);
      for (int32_t k = 0; k < s.shape.obs_len; ++k) obs[k] = compact.obs(src)[k], nobs[k] = compact.next_obs(src)[k];
      for (int32_t k = 0; k < s.shape.act_len; ++k) act[k] = compact.act(src)[k];
      for (int32_t k = 0; k < s.shape.rew_len; ++k) rew[k] = compact.rew(src)[k];
      for (int32_t k = 0; k < s.shape.state_len; ++k) st[k] = compact.state(src)[k], nst[k] = compact.next_state(src)[k];
      big.add(obs.data(), act.data(), rew.data(), nobs.data(), st.data(), nst.data(), compact.done(src) != 0.0f);
      big_idx[static_cast<size_t>(next_copy)] = r;
      compact_idx[static_cast<size_t>(next_copy)] = src;
      ++next_copy;
    } else {
      add_random(big, junk, false, /*nan=*/true);
    }
  }
  ASSERT_EQ(next_copy, batch);
  ASSERT_EQ(big.size(), 4096);
  Rng ia(21), ib(21), na(22), nb(22);
  Maddpg a(s.layout, cfg, ia), b(s.layout, cfg, ib);
  for (int r = 0; r < 3; ++r) {
    const auto la = a.update(big, big_idx, na, pool());
    const auto lb = b.update(compact, compact_idx, nb, pool());
    EXPECT_TRUE(std::isfinite(la.critic) && std::isfinite(la.actor));
    EXPECT_EQ(la.critic, lb.critic);
    EXPECT_EQ(la.actor, lb.actor);
  }
  for (size_t u = 0; u < a.units().size(); ++u) {
    EXPECT_TRUE(same(a.units()[u].actor, b.units()[u].actor));
    EXPECT_TRUE(same(a.units()[u].critic[0], b.units()[u].critic[0]));
    EXPECT_TRUE(a.units()[u].actor.w[0].allFinite());
  }
}

TEST(MaddpgAct, DeterministicActionsAreTanhOfTheActorAndNoiseIsClipped) {
  const Scene s = make_setup(3, 1, 5, 3, true);
  TrainerConfig cfg = small_config();
  cfg.share_pursuers = true;
  Rng init(31);
  Maddpg m(s.layout, cfg, init);
  const int32_t nw = 3, na = 4, stride = 5;
  Rng data(32);
  std::vector<double> obs(static_cast<size_t>(nw * na * stride)), act(static_cast<size_t>(nw * na * 2));
  for (double& o : obs) o = data.uniform(-2.0, 2.0);
  Rng noise(0);
  m.act(obs.data(), nw, 0.0, noise, act.data());
  EXPECT_EQ(noise.state(), Rng(0).state()) << "no noise: no draws";
  for (int32_t w = 0; w < nw; ++w)
    for (int32_t i = 0; i < na; ++i) {
      const Unit& u = m.units()[static_cast<size_t>(unit_of(m, i))];
      VecD o(u.obs_dim);
      for (int32_t d = 0; d < u.obs_dim; ++d) o[d] = obs[static_cast<size_t>((w * na + i) * stride + d)];
      const VecD pre = forward_d(to_double(u.actor), o);
      for (int d = 0; d < 2; ++d)
        EXPECT_NEAR(act[static_cast<size_t>((w * na + i) * 2 + d)], std::tanh(pre[d]), 1e-6) << "world " << w << " agent " << i;
    }
  std::vector<double> noisy(act.size());
  Rng n2(5);
  m.act(obs.data(), nw, 5.0, n2, noisy.data());  // huge noise: most actions clip to +-1
  int clipped = 0;
  for (size_t k = 0; k < noisy.size(); ++k) {
    EXPECT_GE(noisy[k], -1.0);
    EXPECT_LE(noisy[k], 1.0);
    clipped += std::abs(noisy[k]) == 1.0;
  }
  EXPECT_GT(clipped, static_cast<int>(noisy.size()) / 2);
}

// ---------------------------------------------------------------------------------------------
// The replay buffer.

TEST(ReplayBuffer, RingOverwritesTheOldestRowsAndConvertsToFloat) {
  const ReplayShape shape{2, 2, 1, 1};
  ReplayBuffer buf(5, shape);
  EXPECT_EQ(buf.size(), 0);
  std::vector<int64_t> idx;
  Rng rng(1);
  try {
    buf.sample(rng, 4, idx);
    ADD_FAILURE() << "sampling an empty buffer must fail";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::state);
  }
  for (int k = 0; k < 7; ++k) {
    const double v = k + 0.1;
    const double obs[2] = {v, -v}, act[2] = {v / 10, 0}, rew[1] = {10 * v}, nobs[2] = {v + 1, 0}, st[1] = {v}, nst[1] = {-v};
    buf.add(obs, act, rew, nobs, st, nst, k == 5);
    EXPECT_EQ(buf.size(), std::min(k + 1, 5));
    EXPECT_EQ(buf.rows_added(), k + 1);
  }
  // Rows 0 and 1 hold transitions 5 and 6, rows 2..4 transitions 2..4.
  const int expect_k[5] = {5, 6, 2, 3, 4};
  for (int r = 0; r < 5; ++r) {
    const double v = expect_k[r] + 0.1;
    EXPECT_EQ(buf.obs(r)[0], static_cast<float>(v));
    EXPECT_EQ(buf.obs(r)[1], static_cast<float>(-v));
    EXPECT_EQ(buf.act(r)[0], static_cast<float>(v / 10));
    EXPECT_EQ(buf.rew(r)[0], static_cast<float>(10 * v));
    EXPECT_EQ(buf.next_obs(r)[0], static_cast<float>(v + 1));
    EXPECT_EQ(buf.state(r)[0], static_cast<float>(v));
    EXPECT_EQ(buf.next_state(r)[0], static_cast<float>(-v));
    EXPECT_EQ(buf.done(r), expect_k[r] == 5 ? 1.0f : 0.0f);
  }
}

TEST(ReplayBuffer, SamplingIsUniformOverStoredRowsAndReproducible) {
  const ReplayShape shape{1, 2, 1, 0};
  ReplayBuffer buf(1000, shape);
  const double z[2] = {0, 0};
  for (int k = 0; k < 10; ++k) buf.add(z, z, z, z, nullptr, nullptr, false);
  Rng a(3), b(3);
  std::vector<int64_t> ia, ib;
  buf.sample(a, 20000, ia);
  buf.sample(b, 20000, ib);
  EXPECT_EQ(ia, ib);
  std::vector<int> count(10, 0);
  for (int64_t i : ia) {
    ASSERT_GE(i, 0);
    ASSERT_LT(i, 10) << "only stored rows are sampled";
    ++count[static_cast<size_t>(i)];
  }
  for (int c : count) EXPECT_NEAR(c, 2000, 200);  // ~4.7 sigma
  // A sample reuses the caller's vector (no per-sample allocation once sized).
  const int64_t* data = ia.data();
  buf.sample(a, 100, ia);
  EXPECT_EQ(ia.data(), data);
  EXPECT_EQ(ia.size(), 100u);
}

TEST(ReplayBuffer, RestoreColumnsRejectsImpossibleCursors) {
  const ReplayShape shape{1, 2, 1, 0};
  ReplayBuffer full(10, shape);
  const double z[2] = {0, 0};
  for (int k = 0; k < 13; ++k) full.add(z, z, z, z, nullptr, nullptr, false);
  const ReplayBuffer::Columns c = full.columns();
  ReplayBuffer ok(10, shape);
  ok.restore_columns(c, 10, 3);
  EXPECT_EQ(ok.size(), 10);
  EXPECT_EQ(ok.rows_added() % 10, 3);
  for (auto [size, next] : {std::pair<int64_t, int64_t>{11, 0}, {-1, 0}, {4, 5}, {10, 10}, {3, -1}}) {
    ReplayBuffer buf(10, shape);
    try {
      buf.restore_columns(c, size, next);
      ADD_FAILURE() << "accepted size " << size << " next " << next;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Errc::format);
      EXPECT_NE(std::string(e.what()).find("capacity 10"), std::string::npos) << e.what();
    }
    EXPECT_EQ(buf.size(), 0);
  }
}

// The round's blocks run in parallel: 1, 2 and 3 threads give bit-identical networks, Adam
// states and losses over rounds, with and without sharing, twin critics and smoothing noise.
TEST(MaddpgThreads, AnyNumberOfThreadsGivesTheSameBits) {
  struct Setting {
    const char* name;
    bool share, twin;
    double target_noise;
  };
  for (const Setting v : {Setting{"per-agent", false, false, 0.0}, Setting{"shared", true, false, 0.0},
                          Setting{"td3", false, true, 0.2}, Setting{"shared td3", true, true, 0.2}}) {
    SCOPED_TRACE(v.name);
    const Scene s = make_setup(4, 1, 5, 6, true);
    TrainerConfig cfg = small_config();
    cfg.share_pursuers = v.share;
    cfg.twin_critics = v.twin;
    cfg.target_noise = v.target_noise;
    cfg.policy_delay = v.twin ? 2 : 1;
    cfg.batch_size = 300;  // several blocks of columns per unit (the round's tasks)
    ReplayBuffer buf(cfg.replay_capacity, s.shape);
    Rng data(21);
    fill(buf, data, 300);
    std::vector<std::unique_ptr<Maddpg>> runs;
    std::vector<std::vector<Maddpg::Losses>> losses;
    for (int32_t threads : {1, 2, 3}) {
      dener::core::ThreadPool p(threads);
      Rng init(5), noise(6);
      auto m = std::make_unique<Maddpg>(s.layout, cfg, init);
      std::vector<Maddpg::Losses> l;
      for (int r = 0; r < 4; ++r) l.push_back(m->update(buf, sample(buf, 30 + r, cfg.batch_size), noise, p));
      EXPECT_EQ(noise.state(), [&] {
        Rng again(6);
        if (v.target_noise > 0.0)
          for (int k = 0; k < 4 * 2 * 2 * 5 * cfg.batch_size; ++k) again.next_u64();
        return again.state();
      }()) << threads << " threads: the same draws";
      runs.push_back(std::move(m));
      losses.push_back(std::move(l));
    }
    for (size_t t = 1; t < runs.size(); ++t) {
      for (size_t r = 0; r < losses[0].size(); ++r) {
        EXPECT_EQ(losses[t][r].critic, losses[0][r].critic) << "round " << r;
        EXPECT_EQ(losses[t][r].actor, losses[0][r].actor) << "round " << r;
      }
      for (size_t u = 0; u < runs[0]->units().size(); ++u) {
        const Unit& a = runs[0]->units()[u];
        const Unit& b = runs[t]->units()[u];
        EXPECT_TRUE(same(a.actor, b.actor)) << "unit " << u;
        EXPECT_TRUE(same(a.actor_target, b.actor_target)) << "unit " << u;
        for (size_t c = 0; c < a.critic.size(); ++c) {
          EXPECT_TRUE(same(a.critic[c], b.critic[c])) << "unit " << u;
          EXPECT_TRUE(same(a.critic_target[c], b.critic_target[c])) << "unit " << u;
          EXPECT_EQ(a.critic_opt[c].t, b.critic_opt[c].t);
        }
      }
    }
  }
}

// An update round is the trainer's other hot path: once its scratch is sized (the first round
// of a batch size, and of an actor round), rounds on the pool allocate nothing, with and
// without sharing, twin critics and smoothing noise.
TEST(MaddpgUpdate, RoundsAllocateNothingOnceSized) {
  if (!dener_test::alloc_counter_available()) GTEST_SKIP() << "no allocation counter on this platform";
  for (const bool share : {false, true})
    for (const bool td3 : {false, true}) {
      SCOPED_TRACE(std::string(share ? "shared" : "per-agent") + (td3 ? ", td3" : ""));
      const Scene s = make_setup(4, 1, 5, 6, true);
      TrainerConfig cfg = small_config();
      cfg.share_pursuers = share;
      cfg.twin_critics = td3;
      cfg.target_noise = td3 ? 0.2 : 0.0;
      cfg.policy_delay = td3 ? 2 : 1;
      cfg.batch_size = 300;  // several blocks of columns per unit
      ReplayBuffer buf(cfg.replay_capacity, s.shape);
      Rng data(21), init(5), noise(6);
      fill(buf, data, 300);
      Maddpg m(s.layout, cfg, init);
      std::vector<std::vector<int64_t>> idx;
      for (uint64_t r = 0; r < 6; ++r) idx.push_back(sample(buf, 40 + r, cfg.batch_size));
      m.update(buf, idx[0], noise, pool());  // sizes the scratch (an actor round)
      m.update(buf, idx[1], noise, pool());  // and a critic-only round with policy_delay 2
      const int64_t allocations = dener_test::allocations_during([&] {
        for (size_t r = 2; r < idx.size(); ++r) m.update(buf, idx[r], noise, pool());
      });
      EXPECT_EQ(allocations, 0) << dener_test::alloc_counter_kind();
    }
}

}  // namespace
