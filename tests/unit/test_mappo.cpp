// MAPPO (core/learn/mappo): the PPO losses' gradients against central differences of an
// independent double implementation, the clipped objective's flat regions, GAE against a plain
// recursion, the whole network's first Adam step against the finite-difference gradient, the
// same bits whatever the thread count, bit-identical resume mid-rollout and between epochs,
// policy export, and that it learns on quick_knn's world.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"

#include "eval_distance.hpp"
#include "temp_dir.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "dener/core/error.hpp"
#include "dener/core/learn/checkpoint.hpp"
#include "dener/core/learn/mappo/mappo_learner.hpp"
#include "dener/core/learn/mappo/ppo.hpp"
#include "dener/core/learn/policy.hpp"
#include "dener/core/learn/safetensors.hpp"
#include "dener/core/learn/trainer.hpp"
#include "dener/core/world.hpp"

namespace {

using dener::core::Errc;
using dener::core::Error;
using dener::core::Rng;
using dener::core::ThreadPool;
using dener::core::World;
using dener::core::WorldConfig;
using namespace dener::core::learn;
using namespace dener::core::learn::mappo;
using dener::test::TempDir;

constexpr double kPi = 3.14159265358979323846;

// ---- independent double references ------------------------------------------------------------

double ref_log_prob(const double* z, const double* mu, const double* ls) {
  double lp = 0.0;
  for (int d = 0; d < 2; ++d) {
    const double s = std::exp(ls[d]);
    const double t = std::tanh(z[d]);
    lp += -0.5 * std::pow((z[d] - mu[d]) / s, 2) - std::log(s) - 0.5 * std::log(2 * kPi) - std::log(1 - t * t);
  }
  return lp;
}

double ref_huber(double e, double delta) {
  return std::abs(e) <= delta ? 0.5 * e * e : delta * (std::abs(e) - 0.5 * delta);
}

// -mean min(r A, clip(r) A), r = pi(z | mu, ls) / pi_old.
double ref_surrogate(const std::vector<double>& mu, const double* ls, const Mat& z, const std::vector<float>& logp_old,
                     const std::vector<float>& adv, double clip) {
  const size_t n = adv.size();
  double l = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double zi[2] = {z(0, static_cast<Eigen::Index>(i)), z(1, static_cast<Eigen::Index>(i))};
    const double r = std::exp(ref_log_prob(zi, &mu[2 * i], ls) - logp_old[i]);
    l -= std::min(r * adv[i], std::clamp(r, 1 - clip, 1 + clip) * adv[i]);
  }
  return l / static_cast<double>(n);
}

double ref_value_loss(const std::vector<double>& v, const std::vector<float>& old, const std::vector<float>& target,
                      const PpoSettings& s) {
  double l = 0.0;
  for (size_t i = 0; i < v.size(); ++i) {
    double li = ref_huber(target[i] - v[i], s.huber_delta);
    if (s.clip_value) {
      const double vc = old[i] + std::clamp(v[i] - old[i], -s.clip, s.clip);
      li = std::max(li, ref_huber(target[i] - vc, s.huber_delta));
    }
    l += li;
  }
  return s.value_coef * l / static_cast<double>(v.size());
}

struct Batch {
  Mat mu, z;
  Vec ls;
  std::vector<float> logp_old, adv;
};

// Ratios spread over [0.5, 1.6] (inside and outside the clip range), advantages of both signs.
Batch random_batch(uint64_t seed, int n) {
  Rng rng(seed);
  Batch b;
  b.mu.resize(2, n);
  b.z.resize(2, n);
  b.ls = Vec(2);
  b.ls << -0.3f, 0.2f;
  for (int i = 0; i < n; ++i) {
    double z[2], mu[2];
    for (int d = 0; d < 2; ++d) {
      b.mu(d, i) = static_cast<float>(rng.uniform(-1.0, 1.0));
      b.z(d, i) = static_cast<float>(b.mu(d, i) + 0.8 * rng.normal());
      z[d] = b.z(d, i);
      mu[d] = b.mu(d, i);
    }
    const double ls[2] = {b.ls[0], b.ls[1]};
    b.logp_old.push_back(static_cast<float>(ref_log_prob(z, mu, ls) - std::log(rng.uniform(0.5, 1.6))));
    b.adv.push_back(static_cast<float>(rng.normal()));
  }
  return b;
}

// ---- losses -----------------------------------------------------------------------------------

TEST(MappoLoss, LogProbHasTheTanhCorrection) {
  const double z[2] = {0.7, -2.5}, mu[2] = {0.1, -1.0}, ls[2] = {-0.5, 0.3};
  EXPECT_NEAR(squashed_log_prob(z, mu, ls), ref_log_prob(z, mu, ls), 1e-12);
  const double big[2] = {30.0, -30.0};  // 1 - tanh^2 underflows in double; the stable form does not
  EXPECT_TRUE(std::isfinite(squashed_log_prob(big, mu, ls)));
  EXPECT_NEAR(gaussian_entropy(ls), 1.0 + std::log(2 * kPi) + ls[0] + ls[1], 1e-12);
}

TEST(MappoLoss, SurrogateGradientMatchesCentralDifferences) {
  const int n = 64;
  const double clip = 0.2;
  Batch b = random_batch(3, n);
  Mat dmu;
  Eigen::Vector2d dls = Eigen::Vector2d::Zero();
  int64_t clipped = 0;
  const double loss = surrogate_loss_grad(b.mu, b.ls, b.z, b.logp_old.data(), b.adv.data(), n, clip, dmu, dls, &clipped);
  std::vector<double> mu(b.mu.data(), b.mu.data() + 2 * n);
  double ls[2] = {b.ls[0], b.ls[1]};
  EXPECT_NEAR(loss, ref_surrogate(mu, ls, b.z, b.logp_old, b.adv, clip), 1e-9);
  EXPECT_GT(clipped, 5) << "the batch must reach the clipped regions";
  EXPECT_LT(clipped, n - 5);
  const double eps = 1e-6;
  int checked = 0;
  for (int k = 0; k < 2 * n; ++k) {
    const double keep = mu[static_cast<size_t>(k)];
    mu[static_cast<size_t>(k)] = keep + eps;
    const double lp = ref_surrogate(mu, ls, b.z, b.logp_old, b.adv, clip);
    mu[static_cast<size_t>(k)] = keep - eps;
    const double lm = ref_surrogate(mu, ls, b.z, b.logp_old, b.adv, clip);
    mu[static_cast<size_t>(k)] = keep;
    const double fd = (lp - lm) / (2 * eps);
    EXPECT_NEAR(dmu.data()[k], fd, 1e-5 + 1e-4 * std::abs(fd)) << "mu entry " << k;
    ++checked;
  }
  for (int d = 0; d < 2; ++d) {
    const double keep = ls[d];
    ls[d] = keep + eps;
    const double lp = ref_surrogate(mu, ls, b.z, b.logp_old, b.adv, clip);
    ls[d] = keep - eps;
    const double lm = ref_surrogate(mu, ls, b.z, b.logp_old, b.adv, clip);
    ls[d] = keep;
    EXPECT_NEAR(dls[d], (lp - lm) / (2 * eps), 1e-6 + 1e-5 * std::abs(dls[d])) << "log_std " << d;
  }
  EXPECT_EQ(checked, 2 * n);
}

TEST(MappoLoss, ClippedObjectiveIsFlatOutsideTheClipRange) {
  const double clip = 0.2;
  Mat mu(2, 1), z(2, 1), dmu;
  mu << 0.1f, -0.2f;
  z << 0.4f, 0.3f;
  Vec ls(2);
  ls << 0.0f, 0.0f;
  const double zd[2] = {z(0, 0), z(1, 0)}, md[2] = {mu(0, 0), mu(1, 0)}, lsd[2] = {0.0, 0.0};
  const double lp = ref_log_prob(zd, md, lsd);
  struct Case {
    double ratio, adv;
    bool flat;
  };
  for (const Case c : {Case{1.5, 1.0, true}, Case{0.6, -1.0, true}, Case{1.5, -1.0, false}, Case{0.6, 1.0, false},
                       Case{1.1, 1.0, false}, Case{0.9, -1.0, false}}) {
    SCOPED_TRACE("ratio " + std::to_string(c.ratio) + " adv " + std::to_string(c.adv));
    const float old = static_cast<float>(lp - std::log(c.ratio)), adv = static_cast<float>(c.adv);
    Eigen::Vector2d dls = Eigen::Vector2d::Zero();
    const double l0 = surrogate_loss_grad(mu, ls, z, &old, &adv, 1, clip, dmu, dls);
    Mat moved = mu;
    moved(0, 0) += 0.01f;  // a small move keeps the ratio on the same side of the range
    Mat dmu2;
    Eigen::Vector2d dls2 = Eigen::Vector2d::Zero();
    const double l1 = surrogate_loss_grad(moved, ls, z, &old, &adv, 1, clip, dmu2, dls2);
    if (c.flat) {
      EXPECT_EQ(dmu(0, 0), 0.0f);
      EXPECT_EQ(dmu(1, 0), 0.0f);
      EXPECT_EQ(dls[0], 0.0);
      EXPECT_EQ(l0, l1) << "the objective does not move outside the clip range";
      EXPECT_NEAR(l0, -std::clamp(c.ratio, 1 - clip, 1 + clip) * c.adv, 1e-6);
    } else {
      EXPECT_NE(dmu(0, 0), 0.0f);
      EXPECT_NE(l0, l1);
    }
  }
}

TEST(MappoLoss, ValueGradientMatchesCentralDifferences) {
  for (const bool clip_value : {false, true}) {
    SCOPED_TRACE(clip_value ? "clipped" : "plain");
    PpoSettings s;
    s.clip = 0.2;
    s.value_coef = 0.7;
    s.huber_delta = 1.0;  // both the quadratic and the linear part
    s.clip_value = clip_value;
    Rng rng(9);
    const int n = 80;
    Mat v(1, n), dv;
    std::vector<float> old, target;
    for (int i = 0; i < n; ++i) {
      v(0, i) = static_cast<float>(rng.uniform(-2.0, 2.0));
      old.push_back(static_cast<float>(v(0, i) + rng.uniform(-0.5, 0.5)));
      target.push_back(static_cast<float>(v(0, i) + 2.0 * rng.normal()));
    }
    const double loss = value_loss_grad(v, old.data(), target.data(), n, s, dv);
    std::vector<double> vd(v.data(), v.data() + n);
    EXPECT_NEAR(s.value_coef * loss, ref_value_loss(vd, old, target, s), 1e-9);
    const double eps = 1e-6;
    for (int i = 0; i < n; ++i) {
      const double keep = vd[static_cast<size_t>(i)];
      vd[static_cast<size_t>(i)] = keep + eps;
      const double lp = ref_value_loss(vd, old, target, s);
      vd[static_cast<size_t>(i)] = keep - eps;
      const double lm = ref_value_loss(vd, old, target, s);
      vd[static_cast<size_t>(i)] = keep;
      const double fd = (lp - lm) / (2 * eps);
      EXPECT_NEAR(dv(0, i), fd, 1e-6 + 1e-4 * std::abs(fd)) << "sample " << i;
    }
  }
}

TEST(MappoGae, MatchesAPlainRecursionWithEpisodeEnds) {
  const int T = 12;
  Rng rng(4);
  std::vector<float> r(T), v(T), nv(T), adv(T), ret(T);
  std::vector<uint8_t> term(T, 0), ended(T, 0);
  for (int t = 0; t < T; ++t) {
    r[t] = static_cast<float>(rng.normal());
    v[t] = static_cast<float>(rng.normal());
    nv[t] = static_cast<float>(rng.normal());
  }
  ended[4] = 1;               // truncated: bootstraps from V(final obs), the recursion stops
  term[8] = ended[8] = 1;     // terminated: no bootstrap
  const double g = 0.9, lam = 0.8;
  gae(T, r.data(), v.data(), nv.data(), term.data(), ended.data(), 1, 1, g, lam, adv.data(), ret.data());
  for (int t = 0; t < T; ++t) {
    // A_t = sum_l (g lam)^l delta_{t+l} up to the episode's end.
    double a = 0.0, f = 1.0;
    for (int s = t; s < T; ++s) {
      const double delta = r[s] + (term[s] ? 0.0 : g * nv[s]) - v[s];
      a += f * delta;
      if (ended[s]) break;
      f *= g * lam;
    }
    EXPECT_NEAR(adv[t], a, 1e-5) << "t " << t;
    EXPECT_NEAR(ret[t], a + v[t], 1e-5) << "t " << t;
  }
}

TEST(MappoValueNorm, DebiasedRunningMeanAndStd) {
  ValueNorm n;
  const std::vector<float> x = {1, 2, 3, 4}, y = {10, 12};
  n.update(x.data(), 4);
  EXPECT_NEAR(n.mean(), 2.5, 1e-9);
  EXPECT_NEAR(n.std(), std::sqrt(1.25), 1e-6);
  n.update(y.data(), 2);
  // Two updates of (almost) equal weight: the mean of the batch means.
  EXPECT_NEAR(n.mean(), (2.5 + 11.0) / 2, 1e-4);
  EXPECT_NEAR(n.denormalize(n.normalize(3.7)), 3.7, 1e-12);
}

// ---- the learner ------------------------------------------------------------------------------

// 2 pursuers and 1 evader with 5-d observations, a 6-d state.
AgentLayout small_layout() {
  AgentLayout l;
  l.n_agents = 3;
  l.n_pursuers = 2;
  l.obs_stride = 5;
  l.obs_dim = {5, 5, 5};
  l.state_len = 6;
  l.episode_length = 4;
  return l;
}

TrainerConfig mappo_config() {
  TrainerConfig c;
  c.algorithm = Algorithm::mappo;
  c.hidden = 8;
  c.layers = 2;
  c.n_worlds = 3;
  c.ppo_rollout_length = 10;
  c.ppo_epochs = 1;
  c.ppo_minibatches = 1;
  c.ppo_max_grad_norm = 0.0;
  c.ppo_actor_lr = 1e-4;
  c.ppo_critic_lr = 1e-4;
  c.ppo_entropy_coef = 0.05;
  c.ppo_huber_delta = 1.0;
  c.ppo_log_std_init = -0.5;
  c.seed = 7;
  return c;
}

// Fills the learner's rollout with random steps (episodes of layout.episode_length, truncated).
void fill_rollout(MappoLearner& L, const AgentLayout& l, const TrainerConfig& c, Rng& data, Rng& act_rng) {
  const int32_t W = c.n_worlds, A = l.n_agents;
  std::vector<double> obs(static_cast<size_t>(W * A * l.obs_stride)), next(obs.size()), act(static_cast<size_t>(W * A * 2)),
      rew(static_cast<size_t>(W * A)), st(static_cast<size_t>(W * l.state_len)), nst(st.size());
  std::vector<uint8_t> term(static_cast<size_t>(W), 0), trunc(static_cast<size_t>(W), 0);
  for (int32_t t = 0; t < c.ppo_rollout_length; ++t) {
    for (double& x : obs) x = data.normal();
    for (double& x : next) x = data.normal();
    for (double& x : st) x = data.normal();
    for (double& x : nst) x = data.normal();
    for (double& x : rew) x = data.normal();
    for (int32_t w = 0; w < W; ++w) trunc[static_cast<size_t>(w)] = (t % l.episode_length) == l.episode_length - 1;
    term[0] = t == 5;
    L.act(obs.data(), W, ActMode::rollout, 0, act_rng, act.data());
    L.store(VecTransition{W, obs.data(), act.data(), rew.data(), next.data(), st.data(), nst.data(), term.data(),
                          trunc.data()});
  }
}

// A double MLP (ReLU hidden layers, linear output) with parameters from an MlpParams.
struct MlpD {
  std::vector<Eigen::MatrixXd> w;
  std::vector<Eigen::VectorXd> b;
  explicit MlpD(const MlpParams& p) {
    for (size_t l = 0; l < p.w.size(); ++l) {
      w.push_back(p.w[l].cast<double>());
      b.push_back(p.b[l].cast<double>());
    }
  }
  Eigen::VectorXd operator()(const Eigen::VectorXd& x) const {
    Eigen::VectorXd h = x;
    for (size_t l = 0; l < w.size(); ++l) {
      h = w[l] * h + b[l];
      if (l + 1 < w.size()) h = h.cwiseMax(0.0);
    }
    return h;
  }
};

// The unit's actor loss (surrogate minus entropy bonus) and value loss over its whole rollout
// (one minibatch), from its stored rollout, in double.
double actor_loss_d(const Unit& u, const MlpD& actor, const double* ls, const PpoSettings& s) {
  const Eigen::Index n = u.roll.obs.cols();
  double l = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXd mu = actor(u.roll.obs.col(i).cast<double>());
    const double z[2] = {u.roll.z(0, i), u.roll.z(1, i)};
    const double r = std::exp(ref_log_prob(z, mu.data(), ls) - u.roll.logp[i]);
    const double a = u.roll.adv[i];
    l -= std::min(r * a, std::clamp(r, 1 - s.clip, 1 + s.clip) * a);
  }
  return l / static_cast<double>(n) - s.entropy_coef * (1.0 + std::log(2 * kPi) + ls[0] + ls[1]);
}

double value_loss_d(const Unit& u, const MlpD& critic, const PpoSettings& s) {
  const Eigen::Index n = u.roll.obs.cols();
  std::vector<double> v(static_cast<size_t>(n));
  std::vector<float> old(static_cast<size_t>(n)), target(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    v[static_cast<size_t>(i)] = critic(u.roll.critic_in.col(i).cast<double>())[0];
    old[static_cast<size_t>(i)] = u.roll.value_old[i];
    target[static_cast<size_t>(i)] = u.roll.target[i];
  }
  return ref_value_loss(v, old, target, s);
}

// Checks that params moved by -lr sign(dJ/dp) (Adam's first step) for every entry whose
// central-difference gradient is clearly non-zero; returns the entries checked.
template <class LossFn>
int check_first_step(MlpParams before, const MlpParams& after, double lr, LossFn loss, const std::string& what) {
  int checked = 0;
  for (size_t l = 0; l < before.w.size(); ++l)
    for (int kind = 0; kind < 2; ++kind) {
      float* p = kind == 0 ? before.w[l].data() : before.b[l].data();
      const float* q = kind == 0 ? after.w[l].data() : after.b[l].data();
      const Eigen::Index n = kind == 0 ? before.w[l].size() : before.b[l].size();
      for (Eigen::Index k = 0; k < n; ++k) {
        const float keep = p[k];
        const float hi = keep + 1e-3f, lo = keep - 1e-3f;
        p[k] = hi;
        const double jp = loss(before);
        p[k] = lo;
        const double jm = loss(before);
        p[k] = keep;
        const double g = (jp - jm) / (static_cast<double>(hi) - static_cast<double>(lo));
        // Adam's first step is lr g / (|g| + eps / sqrt(1 - beta2)): lr sign(g) within 2% here.
        if (std::abs(g) < 2e-2) continue;
        EXPECT_NEAR(static_cast<double>(q[k]) - keep, -lr * (g > 0 ? 1 : -1), 0.05 * lr)
            << what << " layer " << l << (kind ? " b" : " w") << " entry " << k << " dJ/dp " << g;
        ++checked;
      }
    }
  return checked;
}

TEST(MappoUpdate, FirstStepFollowsTheFiniteDifferenceGradientOfBothLosses) {
  for (const bool share : {true, false}) {
    SCOPED_TRACE(share ? "shared" : "per agent");
    const AgentLayout l = small_layout();
    TrainerConfig c = mappo_config();
    c.ppo_share = share;
    MappoLearner L(l, c);
    Rng data(11), act_rng(12), rng(13);
    fill_rollout(L, l, c, data, act_rng);
    std::vector<Unit> before = L.units();
    ThreadPool pool(2);
    L.update(rng, pool);
    ASSERT_EQ(L.units().size(), share ? 2u : 3u);
    int checked = 0;
    for (size_t i = 0; i < L.units().size(); ++i) {
      const Unit& u = L.units()[i];  // its rollout holds the advantages and targets used
      const double ls[2] = {before[i].log_std[0], before[i].log_std[1]};
      checked += check_first_step(
          before[i].actor, u.actor, c.ppo_actor_lr, [&](const MlpParams& p) { return actor_loss_d(u, MlpD(p), ls, L.settings()); },
          "actor " + std::to_string(i));
      checked += check_first_step(
          before[i].critic, u.critic, c.ppo_critic_lr, [&](const MlpParams& p) { return value_loss_d(u, MlpD(p), L.settings()); },
          "critic " + std::to_string(i));
      for (int d = 0; d < 2; ++d) {
        double lsp[2] = {ls[0], ls[1]}, lsm[2] = {ls[0], ls[1]};
        lsp[d] += 1e-4;
        lsm[d] -= 1e-4;
        const MlpD a(before[i].actor);
        const double g = (actor_loss_d(u, a, lsp, L.settings()) - actor_loss_d(u, a, lsm, L.settings())) / 2e-4;
        ASSERT_GT(std::abs(g), 1e-3);
        EXPECT_NEAR(u.log_std[d] - before[i].log_std[d], -c.ppo_actor_lr * (g > 0 ? 1 : -1), 0.05 * c.ppo_actor_lr);
      }
      // The critic sees the agent's own observation only in a unit of several agents.
      EXPECT_EQ(u.critic_dim, (u.agents.size() > 1 ? 5 : 0) + l.state_len);
    }
    EXPECT_GT(checked, 50);
  }
}

TEST(MappoUpdate, ScheduleIsEpochsPerFullRolloutAndActRejectsAFullOne) {
  const AgentLayout l = small_layout();
  TrainerConfig c = mappo_config();
  c.ppo_epochs = 3;
  c.ppo_minibatches = 4;
  MappoLearner L(l, c);
  Rng data(1), act_rng(2), rng(3);
  ThreadPool pool(1);
  EXPECT_FALSE(L.update_ready());
  fill_rollout(L, l, c, data, act_rng);
  EXPECT_EQ(L.progress().since_update, c.ppo_rollout_length * c.n_worlds);
  std::vector<double> obs(static_cast<size_t>(c.n_worlds * 3 * 5)), act(static_cast<size_t>(c.n_worlds * 6));
  EXPECT_THROW(L.act(obs.data(), c.n_worlds, ActMode::rollout, 0, act_rng, act.data()), Error);
  int rounds = 0;
  while (L.update_ready()) L.update(rng, pool), ++rounds;
  EXPECT_EQ(rounds, 3);
  EXPECT_EQ(L.progress().rounds, 3);
  EXPECT_EQ(L.progress().since_update, 0);
  EXPECT_TRUE(std::isfinite(L.progress().losses.actor));
  EXPECT_GT(L.progress().losses.critic, 0.0);
  // Deterministic actions are tanh of the mean network, what the exported policy computes.
  for (double& x : obs) x = data.normal();
  L.act(obs.data(), c.n_worlds, ActMode::deterministic, 0, act_rng, act.data());
  const Unit& u = L.units()[0];
  const MlpD a(u.actor);
  Eigen::VectorXd o(5);
  for (int d = 0; d < 5; ++d) o[d] = static_cast<float>(obs[static_cast<size_t>(5 + d)]);  // world 0, agent 1
  const Eigen::VectorXd mu = a(o);
  EXPECT_NEAR(act[2], std::tanh(mu[0]), 1e-5);
  EXPECT_NEAR(act[3], std::tanh(mu[1]), 1e-5);
}

// The update rounds of a rollout allocate nothing once the first rollout's rounds sized the
// scratch (on a pool of two: blocks and units in parallel).
TEST(MappoUpdate, RoundsAllocateNothingOnceSized) {
  if (!dener_test::alloc_counter_available()) GTEST_SKIP() << "no allocation counter on this platform";
  const AgentLayout l = small_layout();
  TrainerConfig c = mappo_config();
  c.ppo_epochs = 2;
  c.ppo_minibatches = 3;
  c.ppo_max_grad_norm = 0.5;
  MappoLearner L(l, c);
  Rng data(1), act_rng(2), rng(3);
  ThreadPool pool(2);
  fill_rollout(L, l, c, data, act_rng);
  while (L.update_ready()) L.update(rng, pool);
  fill_rollout(L, l, c, data, act_rng);
  int rounds = 0;
  const int64_t allocations = dener_test::allocations_during([&] {
    while (L.update_ready()) L.update(rng, pool), ++rounds;
  });
  EXPECT_EQ(rounds, 2);
  EXPECT_EQ(allocations, 0) << dener_test::alloc_counter_kind();
}

// Every tensor a learner saves, as (name, bytes).
std::vector<std::pair<std::string, std::string>> tensors_of(const Learner& L, bool storage) {
  TensorWriter w;
  L.save(w, storage);
  std::vector<std::pair<std::string, std::string>> out;
  for (const TensorView& v : w.views()) out.emplace_back(v.name, std::string(static_cast<const char*>(v.data), v.nbytes));
  std::sort(out.begin(), out.end());
  return out;
}

TEST(MappoCheckpoint, LearnerResumesBetweenEpochsBitIdentically) {
  TempDir dir;
  const AgentLayout l = small_layout();
  TrainerConfig c = mappo_config();
  c.ppo_epochs = 4;
  c.ppo_minibatches = 2;
  MappoLearner a(l, c);
  Rng data(5), act_rng(6), rng(7);
  ThreadPool pool(2);
  fill_rollout(a, l, c, data, act_rng);
  a.update(rng, pool);
  a.update(rng, pool);
  ASSERT_EQ(a.epoch(), 2);
  TensorWriter w;
  a.save(w, true);
  const std::string path = (dir.path() / "between.safetensors").string();
  save_safetensors(path, w.views(), {});
  MappoLearner b(l, c);
  const SafetensorsFile f = load_safetensors(path);
  b.load(TensorReader(f));
  b.restore_progress(a.progress());
  EXPECT_EQ(b.epoch(), 2);
  EXPECT_EQ(tensors_of(a, true), tensors_of(b, true));
  Rng rng_b = rng;
  while (a.update_ready()) a.update(rng, pool);
  while (b.update_ready()) b.update(rng_b, pool);
  EXPECT_EQ(a.progress().rounds, 4);
  EXPECT_EQ(b.progress().rounds, 4);
  EXPECT_EQ(tensors_of(a, true), tensors_of(b, true));
  EXPECT_EQ(a.progress().losses.actor, b.progress().losses.actor);
}

TEST(MappoCheckpoint, LoadRejectsImpossibleCursorsAndCounters) {
  TempDir dir;
  const AgentLayout l = small_layout();
  const TrainerConfig c = mappo_config();
  MappoLearner a(l, c);
  TensorWriter w;
  a.save(w, true);
  const std::string path = (dir.path() / "empty.safetensors").string();
  save_safetensors(path, w.views(), {});
  MappoLearner b(l, c);
  const SafetensorsFile f = load_safetensors(path);
  b.load(TensorReader(f));
  try {
    b.restore_progress(LearnerProgress{3, 0, {}});
    FAIL() << "since_update must be the rollout's";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::format);
  }
  // A cursor past the rollout's length.
  TensorWriter w2;
  a.save(w2, false);
  w2.add<int64_t>("rollout.cursor", {2}, {c.ppo_rollout_length + 1, 0});
  const std::string p2 = (dir.path() / "bad.safetensors").string();
  save_safetensors(p2, w2.views(), {});
  const SafetensorsFile f2 = load_safetensors(p2);
  try {
    b.load(TensorReader(f2));
    FAIL() << "a cursor past the rollout";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::format);
  }
}

// ---- through the Trainer ------------------------------------------------------------------------

// quick_knn's world (examples/configs/quick_knn.toml): simple_tag's 3 pursuers, 1 evader and 2
// obstacles in 2 m x 2 m, kNN(2), the DeNeR reward; the library's defaults.
WorldConfig quick_knn_world() { return WorldConfig{}; }

// Rollouts of 140 steps (not a multiple of the 25-step episodes: checkpoints fall mid-rollout),
// two minibatches of several column blocks.
TrainerConfig trainer_mappo() {
  TrainerConfig c;
  c.algorithm = Algorithm::mappo;
  c.hidden = 16;
  c.n_worlds = 4;
  c.n_threads = 1;
  c.ppo_rollout_length = 140;
  c.ppo_epochs = 2;
  c.ppo_minibatches = 2;
  c.seed = 99;
  return c;
}

TEST(MappoTrainer, AnyNumberOfThreadsGivesTheSameBits) {
  std::vector<std::vector<std::pair<std::string, std::string>>> runs;
  for (const int32_t threads : {1, 2, 3}) {
    TrainerConfig c = trainer_mappo();
    c.n_threads = threads;
    Trainer t(quick_knn_world(), c);
    t.train(48, nullptr);  // 300 vector steps: 2 rollouts and part of a third
    EXPECT_EQ(t.update_rounds(), 4);
    runs.push_back(tensors_of(t.learner(), true));
  }
  ASSERT_GT(runs[0].size(), 20u);
  EXPECT_EQ(runs[0], runs[1]);
  EXPECT_EQ(runs[0], runs[2]);
}

TEST(MappoTrainer, CheckpointResumesMidRolloutBitIdentically) {
  TempDir dir;
  const std::string path = (dir.path() / "ckpt.safetensors").string();
  Trainer a(quick_knn_world(), trainer_mappo());
  a.train(24, nullptr);  // 150 steps: one rollout done, 10 rows of the next
  ASSERT_EQ(dynamic_cast<const MappoLearner&>(a.learner()).rollout_row(), 10);
  save_checkpoint(a, path, true);
  std::unique_ptr<Trainer> b = load_checkpoint(path);
  EXPECT_EQ(dynamic_cast<const MappoLearner&>(b->learner()).rollout_row(), 10);
  EXPECT_EQ(tensors_of(a.learner(), true), tensors_of(b->learner(), true));
  std::vector<double> da, db;
  a.train(40, [&](const EpisodeMetrics& m) { return da.push_back(m.dist_mean), false; });
  b->train(40, [&](const EpisodeMetrics& m) { return db.push_back(m.dist_mean), false; });
  EXPECT_EQ(da, db);
  EXPECT_EQ(a.update_rounds(), b->update_rounds());
  EXPECT_EQ(tensors_of(a.learner(), true), tensors_of(b->learner(), true));
  // Without the rollout the run goes on from an empty one.
  save_checkpoint(a, path, false);
  std::unique_ptr<Trainer> c = load_checkpoint(path);
  EXPECT_EQ(dynamic_cast<const MappoLearner&>(c->learner()).rollout_row(), 0);
  c->train(4, nullptr);
}

TEST(MappoTrainer, ExportedPolicyActsAsTheTrainersDeterministicActors) {
  TempDir dir;
  const std::string path = (dir.path() / "policy.safetensors").string();
  Trainer t(quick_knn_world(), trainer_mappo());
  t.train(24, nullptr);
  export_policy(t, path);
  Policy p = Policy::load(path);
  ASSERT_EQ(p.n_agents(), t.layout().n_agents);
  World w(t.world_config());
  const int32_t stride = w.obs_stride(), na = w.n_agents();
  std::vector<double> obs(static_cast<size_t>(na * stride)), act(static_cast<size_t>(2 * na)), one(2);
  for (int s = 0; s < 30; ++s) {
    w.observe(obs.data(), stride);
    t.act(obs.data(), act.data(), false);
    for (int32_t i = 0; i < na; ++i) {
      p.act(i, obs.data() + static_cast<size_t>(i) * stride, one.data());
      EXPECT_NEAR(one[0], act[static_cast<size_t>(2 * i)], 1e-6);
      EXPECT_NEAR(one[1], act[static_cast<size_t>(2 * i + 1)], 1e-6);
    }
    w.step(act.data());
  }
}

using dener::test::eval_mean_distance;  // eval_distance.hpp, shared with test_trainer.cpp

// It learns (issue 18, item 4): on quick_knn's world, trained vs untrained (the same trainer
// before train()) mean distance to the evader over 50 fixed evaluation episodes, <= 0.8x, as
// MADDPG's test in test_trainer.cpp. The evader learns at the same time. 3000 episodes on 8
// worlds, rollouts of 100 steps (800 transitions per agent), 5 epochs of 2 minibatches, learning
// rates 3e-3 (465 rounds). Training seeds 0 .. 5 gave ratios 0.50 .. 0.68 (0.56 for seed 0);
// about 3.5 s on the 2-core machine.
TEST(MappoLearning, PursuersGetCloserToTheEvaderThanUntrained) {
  TrainerConfig c;
  c.algorithm = Algorithm::mappo;
  c.n_worlds = 8;
  c.n_threads = 0;
  c.ppo_rollout_length = 100;
  c.ppo_epochs = 5;
  c.ppo_minibatches = 2;
  c.ppo_actor_lr = 3e-3;
  c.ppo_critic_lr = 3e-3;
  c.seed = 0;
  Trainer t(quick_knn_world(), c);
  const double untrained = eval_mean_distance(t, 50);
  t.train(3000, nullptr);
  const double trained = eval_mean_distance(t, 50);
  std::cout << "[ learning ] MAPPO mean pursuer-evader distance over 50 fixed seeds: untrained " << untrained
            << ", trained " << trained << " (ratio " << trained / untrained << "); " << t.update_rounds()
            << " update rounds\n";
  EXPECT_EQ(t.update_rounds(), 465);
  RecordProperty("untrained_distance", std::to_string(untrained));
  RecordProperty("trained_distance", std::to_string(trained));
  EXPECT_LE(trained, 0.8 * untrained);
}

}  // namespace
