// The training loop (core/learn/trainer.hpp): bit-identical results whatever the thread count,
// bit-identical resume from a checkpoint, that it learns on a small task, and the train()
// contract (episode counts, early stop, sane metrics).
#include <gtest/gtest.h>

#include "eval_distance.hpp"
#include "temp_dir.hpp"
#include <stdlib.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "dener/core/error.hpp"
#include "dener/core/learn/checkpoint.hpp"
#include "dener/core/learn/maddpg/maddpg_learner.hpp"
#include "dener/core/learn/policy.hpp"
#include "dener/core/learn/safetensors.hpp"
#include "dener/core/learn/trainer.hpp"
#include "dener/core/world.hpp"

namespace {

namespace fs = std::filesystem;
using dener::core::Errc;
using dener::core::Error;
using dener::core::Protocol;
using dener::core::RewardMode;
using dener::core::World;
using dener::core::WorldConfig;
using namespace dener::core::learn;
using dener::core::learn::maddpg::MaddpgLearner;
using dener::core::learn::maddpg::ReplayBuffer;
using dener::core::learn::maddpg::ReplayShape;

using dener::test::TempDir;

// 2 pursuers, 1 evader, 1 obstacle in the 2 m x 2 m arena, kNN(2) DeNeR reward.
WorldConfig small_world() {
  WorldConfig w;
  w.n_pursuers = 2;
  w.n_evaders = 1;
  w.n_obstacles = 1;
  w.arena_half_size = 1.0;
  w.episode_length = 25;
  w.reward_mode = RewardMode::dener;
  w.protocol = Protocol::knn;
  w.knn_k = 2;
  return w;
}

// Updates within a few hundred episodes, a replay ring that wraps.
TrainerConfig small_trainer() {
  TrainerConfig c;
  c.hidden = 16;
  c.batch_size = 64;
  c.learning_starts = 256;
  c.update_every = 25;
  c.replay_capacity = 5000;
  c.noise_decay_episodes = 300;
  c.n_worlds = 4;
  c.n_threads = 1;
  c.seed = 12345;
  return c;
}

// The trainer's MADDPG learner (the default algorithm), to look at its networks and replay.
const MaddpgLearner& maddpg_of(const Trainer& t) { return dynamic_cast<const MaddpgLearner&>(t.learner()); }
const ReplayBuffer& replay_of(const Trainer& t) { return maddpg_of(t).replay(); }

std::vector<EpisodeMetrics> train_collect(Trainer& t, int64_t episodes) {
  std::vector<EpisodeMetrics> out;
  t.train(episodes, [&](const EpisodeMetrics& m) {
    out.push_back(m);
    return false;
  });
  return out;
}

// Every field but the wall time, bit for bit.
void expect_same_metrics(const std::vector<EpisodeMetrics>& a, const std::vector<EpisodeMetrics>& b) {
  ASSERT_EQ(a.size(), b.size());
  int reported = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    const EpisodeMetrics& x = a[k];
    const EpisodeMetrics& y = b[k];
    const bool same = x.episode == y.episode && x.env_steps == y.env_steps && x.update_rounds == y.update_rounds &&
                      x.pursuer_reward == y.pursuer_reward && x.evader_reward == y.evader_reward &&
                      x.pursuer_terms == y.pursuer_terms && x.evader_terms == y.evader_terms &&
                      x.dist_min == y.dist_min && x.dist_mean == y.dist_mean && x.dist_max == y.dist_max &&
                      x.captures == y.captures && x.mean_degree == y.mean_degree && x.reach_share == y.reach_share &&
                      x.critic_loss == y.critic_loss && x.actor_loss == y.actor_loss && x.noise_std == y.noise_std;
    if (!same && ++reported <= 3)
      ADD_FAILURE() << "episode " << k << " differs: dist_mean " << x.dist_mean << " vs " << y.dist_mean
                    << ", pursuer_reward " << x.pursuer_reward << " vs " << y.pursuer_reward << ", critic_loss "
                    << x.critic_loss << " vs " << y.critic_loss << ", actor_loss " << x.actor_loss << " vs "
                    << y.actor_loss << ", rounds " << x.update_rounds << " vs " << y.update_rounds;
  }
  EXPECT_EQ(reported, 0);
}

bool same(const MlpParams& a, const MlpParams& b) {
  if (a.w.size() != b.w.size()) return false;
  for (size_t l = 0; l < a.w.size(); ++l)
    if (a.w[l] != b.w[l] || a.b[l] != b.b[l]) return false;
  return true;
}

// Networks, targets, Adam moments and step counts, bit for bit.
void expect_same_learner(const Trainer& a, const Trainer& b) {
  const auto& ua = maddpg_of(a).maddpg().units();
  const auto& ub = maddpg_of(b).maddpg().units();
  ASSERT_EQ(ua.size(), ub.size());
  EXPECT_EQ(a.update_rounds(), b.update_rounds());
  for (size_t u = 0; u < ua.size(); ++u) {
    EXPECT_TRUE(same(ua[u].actor, ub[u].actor)) << "actor " << u;
    EXPECT_TRUE(same(ua[u].actor_target, ub[u].actor_target)) << "actor target " << u;
    EXPECT_TRUE(same(ua[u].actor_opt[0].m, ub[u].actor_opt[0].m)) << "actor Adam m " << u;
    EXPECT_TRUE(same(ua[u].actor_opt[0].v, ub[u].actor_opt[0].v)) << "actor Adam v " << u;
    EXPECT_EQ(ua[u].actor_opt[0].t, ub[u].actor_opt[0].t);
    ASSERT_EQ(ua[u].critic.size(), ub[u].critic.size());
    for (size_t c = 0; c < ua[u].critic.size(); ++c) {
      EXPECT_TRUE(same(ua[u].critic[c], ub[u].critic[c])) << "critic " << u << "." << c;
      EXPECT_TRUE(same(ua[u].critic_target[c], ub[u].critic_target[c])) << "critic target " << u << "." << c;
      EXPECT_TRUE(same(ua[u].critic_opt[c].m, ub[u].critic_opt[c].m)) << "critic Adam m " << u << "." << c;
      EXPECT_TRUE(same(ua[u].critic_opt[c].v, ub[u].critic_opt[c].v)) << "critic Adam v " << u << "." << c;
      EXPECT_EQ(ua[u].critic_opt[c].t, ub[u].critic_opt[c].t);
    }
  }
}

// Every slot's rows as update rounds read them (next observations through the buffer's
// sharing), the row count and the cursor.
void expect_same_replay(const ReplayBuffer& a, const ReplayBuffer& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.rows_added(), b.rows_added());
  const ReplayShape& s = a.shape();
  int bad = 0;
  const auto row = [&](const float* x, const float* y, int32_t len, const char* what, int64_t i) {
    if (len == 0 || std::memcmp(x, y, sizeof(float) * static_cast<size_t>(len)) == 0) return;
    if (++bad <= 5) ADD_FAILURE() << what << " of slot " << i << " differs";
  };
  for (int64_t i = 0; i < a.size(); ++i) {
    row(a.obs(i), b.obs(i), s.obs_len, "obs", i);
    row(a.next_obs(i), b.next_obs(i), s.obs_len, "next_obs", i);
    row(a.act(i), b.act(i), s.act_len, "act", i);
    row(a.rew(i), b.rew(i), s.rew_len, "rew", i);
    row(a.state(i), b.state(i), s.state_len, "state", i);
    row(a.next_state(i), b.next_state(i), s.state_len, "next_state", i);
    if (a.done(i) != b.done(i) && ++bad <= 5) ADD_FAILURE() << "done of slot " << i << " differs";
  }
}

void expect_same_worlds(const Trainer& a, const Trainer& b) {
  ASSERT_EQ(a.env().n_worlds(), b.env().n_worlds());
  for (int32_t w = 0; w < a.env().n_worlds(); ++w) {
    const World& x = a.env().world(w);
    const World& y = b.env().world(w);
    EXPECT_EQ(x.rng_state(), y.rng_state()) << "world " << w;
    EXPECT_EQ(x.steps(), y.steps());
    EXPECT_EQ(x.episode(), y.episode());
    for (int32_t i = 0; i < x.n_agents(); ++i) {
      EXPECT_EQ(x.positions()[i].x, y.positions()[i].x);
      EXPECT_EQ(x.positions()[i].y, y.positions()[i].y);
      EXPECT_EQ(x.velocities()[i].x, y.velocities()[i].x);
      EXPECT_EQ(x.velocities()[i].y, y.velocities()[i].y);
    }
  }
}

// Every tensor of two checkpoint files, byte for byte.
void expect_same_tensors(const std::string& pa, const std::string& pb) {
  const SafetensorsFile a = load_safetensors(pa), b = load_safetensors(pb);
  ASSERT_EQ(a.names(), b.names());
  for (const std::string& n : a.names()) {
    const auto x = a.bytes(n), y = b.bytes(n);
    ASSERT_EQ(x.size(), y.size()) << n;
    EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size()), 0) << "tensor " << n;
  }
}

// ---------------------------------------------------------------------------------------------
// (a) Determinism across thread counts.

TEST(TrainerDeterminism, SameResultsWithOneAndTwoThreads) {
  TempDir dir;
  TrainerConfig c1 = small_trainer();
  TrainerConfig c2 = c1;
  c2.n_threads = 2;
  Trainer t1(small_world(), c1), t2(small_world(), c2);
  EXPECT_EQ(t2.env().n_threads(), 2);
  const auto m1 = train_collect(t1, 160);
  const auto m2 = train_collect(t2, 160);
  ASSERT_EQ(m1.size(), 160u);
  ASSERT_GT(t1.update_rounds(), 100) << "the comparison must cover many update rounds";
  expect_same_metrics(m1, m2);
  expect_same_learner(t1, t2);
  expect_same_replay(replay_of(t1), replay_of(t2));
  expect_same_worlds(t1, t2);
  save_checkpoint(t1, dir.file("a.safetensors"), true);
  save_checkpoint(t2, dir.file("b.safetensors"), true);
  expect_same_tensors(dir.file("a.safetensors"), dir.file("b.safetensors"));
  // The same deterministic actions.
  std::vector<double> obs(static_cast<size_t>(t1.layout().n_agents * t1.layout().obs_stride), 0.25);
  std::vector<double> a1(static_cast<size_t>(2 * t1.layout().n_agents)), a2(a1.size());
  t1.act(obs.data(), a1.data(), false);
  t2.act(obs.data(), a2.data(), false);
  EXPECT_EQ(a1, a2);
  // And another seed gives another run (the comparison above is not vacuous).
  TrainerConfig c3 = c1;
  c3.seed = 777;
  Trainer t3(small_world(), c3);
  const auto m3 = train_collect(t3, 8);
  EXPECT_NE(m3[0].dist_mean, m1[0].dist_mean);
}

// ---------------------------------------------------------------------------------------------
// (b) Resume: E1 episodes, checkpoint with replay, load, E2 more == E1 + E2 uninterrupted.

struct ResumeCase {
  const char* name;
  bool td3_shared;
  bool log = false;  // a run's checkpoints: the replay in a log, appended to at every checkpoint
  friend void PrintTo(const ResumeCase& c, std::ostream* os) { *os << c.name; }
};

class TrainerResume : public ::testing::TestWithParam<ResumeCase> {};

TEST_P(TrainerResume, BitIdenticalToAnUninterruptedRun) {
  TrainerConfig cfg = small_trainer();
  if (GetParam().td3_shared) {
    cfg.share_pursuers = true;
    cfg.twin_critics = true;
    cfg.target_noise = 0.2;
    // One round per 4 episodes, and 3 does not divide the rounds done before the checkpoint:
    // the first round after the resume is one without an actor update (checked below), whose
    // reported actor loss is the one of the last actor update, from before the checkpoint.
    cfg.update_every = 100;
    cfg.policy_delay = 3;
    cfg.critic_input = CriticInput::obs;
  }
  const int64_t e1 = 240, e2 = 160;  // 6000 transitions before the checkpoint: the ring has wrapped
  TempDir dir;
  const std::string ckpt = dir.file("ckpt.safetensors");

  Trainer whole(small_world(), cfg);
  const auto m_whole = train_collect(whole, e1 + e2);

  std::vector<EpisodeMetrics> m_parts;
  {
    Trainer first(small_world(), cfg);
    StorageLog log = checkpoint_log(ckpt, cfg);
    if (GetParam().log) {
      // Checkpoints every 40 episodes (1000 rows, a fifth of the ring) append to the log, whose
      // segments (625 rows each) the ring leaves behind and the commits remove.
      for (int64_t e = 0; e < e1; e += 40) {
        const auto part = train_collect(first, 40);
        m_parts.insert(m_parts.end(), part.begin(), part.end());
        save_checkpoint(first, ckpt, log);
      }
      EXPECT_GT(log.segments().front().first, 0) << "segments of evicted rows are gone";
      EXPECT_LE(log.segments().size(), 10u);
    } else {
      m_parts = train_collect(first, e1);
    }
    ASSERT_EQ(first.env_steps(), e1 * 25);
    ASSERT_EQ(replay_of(first).size(), cfg.replay_capacity);
    ASSERT_NE(replay_of(first).rows_added() % cfg.replay_capacity, 0) << "the checkpoint should fall mid-ring";
    ASSERT_GT(first.update_rounds(), 0);
    if (cfg.policy_delay > 1) {
      ASSERT_NE(first.update_rounds() % cfg.policy_delay, 0);
    }
    if (!GetParam().log) save_checkpoint(first, ckpt, true);
  }
  const std::unique_ptr<Trainer> resumed = load_checkpoint(ckpt);
  EXPECT_EQ(resumed->episodes(), e1);
  EXPECT_EQ(resumed->env_steps(), e1 * 25);
  const auto m_rest = train_collect(*resumed, e2);
  m_parts.insert(m_parts.end(), m_rest.begin(), m_rest.end());

  expect_same_metrics(m_whole, m_parts);
  expect_same_learner(whole, *resumed);
  expect_same_replay(replay_of(whole), replay_of(*resumed));
  expect_same_worlds(whole, *resumed);
  const Trainer::Counters a = whole.counters(), b = resumed->counters();
  EXPECT_EQ(a.episodes, b.episodes);
  EXPECT_EQ(a.env_steps, b.env_steps);
  EXPECT_EQ(a.since_update, b.since_update);
  EXPECT_EQ(a.update_rounds, b.update_rounds);
  EXPECT_EQ(a.rng, b.rng);
  EXPECT_EQ(a.act_rng, b.act_rng);
  EXPECT_EQ(a.critic_loss, b.critic_loss);
  EXPECT_EQ(a.actor_loss, b.actor_loss);
  // The configs survive the round trip.
  EXPECT_EQ(resumed->config().share_pursuers, cfg.share_pursuers);
  EXPECT_EQ(resumed->config().policy_delay, cfg.policy_delay);
  EXPECT_EQ(resumed->config().seed, cfg.seed);
  EXPECT_EQ(resumed->world_config().n_obstacles, 1);
}

INSTANTIATE_TEST_SUITE_P(Configs, TrainerResume,
                         ::testing::Values(ResumeCase{"defaults", false}, ResumeCase{"td3_shared_obs", true},
                                           ResumeCase{"defaults_log", false, true}, ResumeCase{"td3_shared_obs_log", true, true}),
                         [](const ::testing::TestParamInfo<ResumeCase>& p) { return std::string(p.param.name); });

TEST(TrainerResumeNoReplay, TheBufferStartsEmptyAndTrainingGoesOn) {
  TempDir dir;
  Trainer t(small_world(), small_trainer());
  train_collect(t, 40);
  save_checkpoint(t, dir.file("c.safetensors"), false);
  const auto r = load_checkpoint(dir.file("c.safetensors"));
  EXPECT_EQ(replay_of(*r).size(), 0);
  EXPECT_EQ(r->episodes(), 40);
  expect_same_learner(t, *r);
  train_collect(*r, 4);  // and it trains on
  EXPECT_EQ(r->episodes(), 44);
}

// ---------------------------------------------------------------------------------------------
// (c) It learns (issue 4, item 7).
//
// Task: 2 pursuers, 1 evader, 1 obstacle, 2 m x 2 m, DeNeR reward with kNN(2), the paper's
// evader (accel 4, max speed 1.3; it learns too). 3000 episodes of 25 steps over 8 worlds,
// batch 256, learning_starts 2000, an update round every 50 transitions (~1460 rounds), noise
// decaying over 2000 episodes. Measure: the pursuers' mean distance to the evader, averaged
// over the steps of 50 fixed evaluation episodes (World::reset_seeded(1000 + k), deterministic
// actors through Trainer::act), trained vs untrained (the same trainer before train()).
// Over 12 training seeds this setting gave ratios 0.34 .. 0.59 (median ~0.50), so the 0.8
// bound has a wide margin; the learning evader did not make it flaky, so nothing is weakened.
// Release: ~5 s on this 2-core machine.

using dener::test::eval_mean_distance;

TEST(TrainerLearning, PursuersGetCloserToTheEvaderThanUntrained) {
  WorldConfig wc = small_world();
  TrainerConfig tc;
  tc.n_worlds = 8;
  tc.n_threads = 1;
  tc.batch_size = 256;
  tc.learning_starts = 2000;
  tc.update_every = 50;
  tc.replay_capacity = 100000;
  tc.noise_decay_episodes = 2000;
  tc.seed = 0;
  Trainer t(wc, tc);
  const double untrained = eval_mean_distance(t, 50);
  const auto start = std::chrono::steady_clock::now();
  double late_train = 0.0;
  int late_n = 0;
  t.train(3000, [&](const EpisodeMetrics& m) {
    if (m.episode >= 2800) late_train += m.dist_mean, ++late_n;
    return false;
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double trained = eval_mean_distance(t, 50);
  std::cout << "[ learning ] mean pursuer-evader distance over 50 fixed seeds: untrained " << untrained
            << ", trained " << trained << " (ratio " << trained / untrained << "); last 200 training episodes "
            << late_train / late_n << "; " << t.update_rounds() << " update rounds in " << seconds << " s\n";
  RecordProperty("untrained_distance", std::to_string(untrained));
  RecordProperty("trained_distance", std::to_string(trained));
  EXPECT_GT(t.update_rounds(), 1000);
  EXPECT_LT(trained, 0.8 * untrained);
  // Trained pursuers also stay near the evader in absolute terms (the arena is 2 m wide).
  EXPECT_LT(trained, 0.9);
}

// ---------------------------------------------------------------------------------------------
// (d) The train() contract and the metrics.

TEST(TrainerTrain, RunsAtLeastTheEpisodesAskedAndStopsWhenTheCallbackSays) {
  Trainer t(small_world(), small_trainer());  // 4 worlds: episodes end 4 at a time
  const auto m = train_collect(t, 10);
  EXPECT_EQ(t.episodes(), 12);
  ASSERT_EQ(m.size(), 12u);
  for (size_t k = 0; k < m.size(); ++k) {
    EXPECT_EQ(m[k].episode, static_cast<int64_t>(k));
    EXPECT_EQ(m[k].env_steps, static_cast<int64_t>(k / 4 + 1) * 25 * 4);
  }
  EXPECT_EQ(t.env_steps(), 12 * 25);

  int calls = 0;
  t.train(100, [&](const EpisodeMetrics& e) {
    ++calls;
    return e.episode == 13;  // the second episode of this call
  });
  // Documented in dener.h: every episode that finishes is reported, also those finishing in the
  // same step as the one whose callback asked to stop; nothing runs after that step.
  EXPECT_EQ(calls, 4) << "every episode of the stopping step is reported, no later one";
  EXPECT_EQ(t.episodes(), 16) << "the worlds of the stopping step finish their episodes";
  train_collect(t, 4);
  EXPECT_EQ(t.episodes(), 20);

  try {
    t.train(0, nullptr);
    ADD_FAILURE() << "train(0) must be rejected";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::invalid_argument);
  }
  t.train(1, nullptr);  // a null callback is fine
  EXPECT_EQ(t.episodes(), 24);
}

// "Train until the callback says stop": the largest count must not overflow the episode target
// (episodes() + episodes is signed overflow: UB, and in practice a negative target, so nothing
// runs).
TEST(TrainerTrain, HugeEpisodeCountRunsUntilTheCallbackStops) {
  Trainer t(small_world(), small_trainer());
  train_collect(t, 4);
  int calls = 0;
  t.train(std::numeric_limits<int64_t>::max(), [&](const EpisodeMetrics&) { return ++calls == 6; });
  EXPECT_EQ(calls, 8);  // the stop comes in the second step's batch of 4, which is reported whole
  EXPECT_EQ(t.episodes(), 12);
}

// learning_starts counts stored transitions, and the buffer never holds more than
// replay_capacity: a larger learning_starts must either be rejected by name or still let
// learning start (once the buffer is full) -- never silently train without a single update.
TEST(TrainerTrain, LearningStartsAboveReplayCapacityIsNotSilentlyIgnored) {
  TrainerConfig c = small_trainer();
  c.replay_capacity = 500;
  c.learning_starts = 1000;
  std::unique_ptr<Trainer> t;
  try {
    t = std::make_unique<Trainer>(small_world(), c);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("learning_starts"), std::string::npos) << e.what();
    return;
  }
  train_collect(*t, 80);  // 2000 transitions
  EXPECT_GT(t->update_rounds(), 0) << "accepted a config under which no update ever runs";
}

TEST(TrainerTrain, MetricsAreConsistent) {
  const WorldConfig wc = small_world();
  const TrainerConfig tc = small_trainer();
  Trainer t(wc, tc);
  const auto ms = train_collect(t, 120);
  ASSERT_EQ(ms.size(), 120u);
  int64_t last_rounds = 0;
  double last_elapsed = 0.0;
  for (const EpisodeMetrics& m : ms) {
    SCOPED_TRACE("episode " + std::to_string(m.episode));
    EXPECT_LE(m.dist_min, m.dist_mean);
    EXPECT_LE(m.dist_mean, m.dist_max);
    EXPECT_GT(m.dist_min, 0.0);
    // Noise: linear from noise_start to noise_end over noise_decay_episodes, by hand; the 4
    // worlds run their episodes together, all with the noise of the batch's first episode
    // (ReportedNoiseIsTheNoiseUsed measures it), so allow the decay of 3 episodes.
    const double f = std::min(1.0, static_cast<double>(m.episode) / static_cast<double>(tc.noise_decay_episodes));
    const double per_episode = (tc.noise_start - tc.noise_end) / static_cast<double>(tc.noise_decay_episodes);
    EXPECT_NEAR(m.noise_std, tc.noise_start + (tc.noise_end - tc.noise_start) * f, 3 * per_episode + 1e-15);
    // Update rounds: none before learning_starts transitions, then one per update_every.
    EXPECT_GE(m.update_rounds, last_rounds);
    last_rounds = m.update_rounds;
    if (m.env_steps < tc.learning_starts) {
      EXPECT_EQ(m.update_rounds, 0);
      EXPECT_EQ(m.critic_loss, 0.0);
    } else {
      EXPECT_LE(m.update_rounds, m.env_steps / tc.update_every);
      EXPECT_GE(m.update_rounds, (m.env_steps - tc.learning_starts) / tc.update_every - 1);
      EXPECT_GT(m.critic_loss, 0.0);
      EXPECT_TRUE(std::isfinite(m.actor_loss));
    }
    // Rewards are the sums of their terms.
    double ps = 0.0, es = 0.0;
    for (int k = 0; k < dener::core::kRewardTerms; ++k) ps += m.pursuer_terms[k], es += m.evader_terms[k];
    EXPECT_NEAR(m.pursuer_reward, ps, 1e-9 * (1.0 + std::abs(ps)));
    EXPECT_NEAR(m.evader_reward, es, 1e-9 * (1.0 + std::abs(es)));
    // DR_P = -w_d dist(pursuer, evader) per step: its episode sum, averaged over pursuers, is
    // -w_d * steps * dist_mean. Shared capture: every pursuer gets w_c per contact of the team.
    EXPECT_NEAR(m.pursuer_terms[dener::core::kTermDistance], -wc.w_distance * wc.episode_length * m.dist_mean, 1e-9);
    EXPECT_NEAR(m.pursuer_terms[dener::core::kTermCapture], wc.w_capture * m.captures, 1e-9);
    EXPECT_GE(m.captures, 0.0);
    EXPECT_EQ(m.captures, std::floor(m.captures));
    // kNN(2) among 3 agents: everyone links to both others, so every pursuer reaches the evader.
    EXPECT_DOUBLE_EQ(m.mean_degree, 2.0);
    EXPECT_DOUBLE_EQ(m.reach_share, 1.0);
    EXPECT_GE(m.elapsed_seconds, last_elapsed);
    last_elapsed = m.elapsed_seconds;
  }
  EXPECT_GT(last_rounds, 50);
  // Noise decays.
  EXPECT_GT(ms.front().noise_std, ms.back().noise_std);
}

// The time profile (Trainer::time_profile): zero when made or loaded, every phase >= 0, the
// update rounds and the worlds' steps > 0 once they ran, the callback's time in `episode`, and
// the phases (which do not overlap) within the wall time of the train() calls. No timing
// thresholds: the sleep in the callback lasts at least its duration on any machine.
TEST(TrainerTrain, TimeProfileSplitsTheWallTimeOfTrainCalls) {
  TempDir dir;
  Trainer t(small_world(), small_trainer());
  const auto sum = [](const Trainer::TimeProfile& p) { return p.act + p.env + p.store + p.update + p.episode; };
  EXPECT_EQ(sum(t.time_profile()), 0.0);
  const auto t0 = std::chrono::steady_clock::now();
  bool slept = false;
  t.train(40, [&](const EpisodeMetrics&) {
    if (!slept) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    slept = true;
    return false;
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_GT(t.update_rounds(), 0);
  const Trainer::TimeProfile p = t.time_profile();
  for (const double s : {p.act, p.env, p.store, p.update, p.episode}) EXPECT_GE(s, 0.0);
  EXPECT_GT(p.update, 0.0);
  EXPECT_GT(p.env, 0.0);
  EXPECT_GE(p.episode, 0.020) << "the callback's sleep is not in the episode phase";
  EXPECT_LE(sum(p), wall);
  // act() outside train() is not training time.
  std::vector<double> obs(static_cast<size_t>(t.layout().n_agents) * t.layout().obs_stride, 0.0), actions(6);
  t.act(obs.data(), actions.data(), false);
  EXPECT_EQ(t.time_profile().act, p.act);
  // A checkpoint does not hold the profile: the loaded trainer starts at zero.
  save_checkpoint(t, dir.file("p.safetensors"), false);
  EXPECT_EQ(sum(load_checkpoint(dir.file("p.safetensors"))->time_profile()), 0.0);
}

// The metric's noise_std is documented as "exploration noise used in this episode". Measure the
// noise actually used from the replay buffer: before the first update the actors are the
// initial ones, so a stored action minus tanh(actor(o)) is the Gaussian noise (where not
// clipped). With a decay from 0.2 to 0 over 4 episodes the 4 worlds' first episodes would get
// 0.2, 0.15, 0.1 and 0.05 if each used its own episode's value.
TEST(TrainerTrain, ReportedNoiseIsTheNoiseUsed) {
  TrainerConfig c = small_trainer();
  c.noise_start = 0.2;
  c.noise_end = 0.0;
  c.noise_decay_episodes = 4;
  c.learning_starts = 5000;  // no update during the episodes looked at
  Trainer t(small_world(), c);
  const auto ms = train_collect(t, 4);
  ASSERT_EQ(ms.size(), 4u);
  ASSERT_EQ(t.update_rounds(), 0);
  const int32_t na = t.layout().n_agents, stride = t.layout().obs_stride, nw = c.n_worlds;
  std::vector<double> obs(static_cast<size_t>(na * stride)), det(static_cast<size_t>(2 * na));
  for (int32_t b = 0; b < nw; ++b) {
    double sq = 0.0;
    int n = 0;
    for (int s = 0; s < 25; ++s) {
      const int64_t row = static_cast<int64_t>(s) * nw + b;  // rows are added step by step, world by world
      for (size_t k = 0; k < obs.size(); ++k) obs[k] = replay_of(t).obs(row)[k];
      t.act(obs.data(), det.data(), false);
      for (int32_t k = 0; k < 2 * na; ++k) {
        const double a = replay_of(t).act(row)[k];
        if (std::abs(a) >= 1.0) continue;  // clipped: not a noise sample
        sq += (a - det[static_cast<size_t>(k)]) * (a - det[static_cast<size_t>(k)]);
        ++n;
      }
    }
    ASSERT_GT(n, 100);
    const double used = std::sqrt(sq / n);
    const EpisodeMetrics& m = ms[static_cast<size_t>(b)];
    EXPECT_NEAR(used / m.noise_std, 1.0, 0.2)  // ~150 samples: the estimate is good to ~6%
        << "world " << b << " (episode " << m.episode << "): reported noise_std " << m.noise_std
        << ", measured noise " << used;
  }
}

TEST(TrainerAct, DeterministicIsRepeatableAndExploringUsesItsOwnStream) {
  Trainer a(small_world(), small_trainer()), b(small_world(), small_trainer());
  const int32_t na = a.layout().n_agents, stride = a.layout().obs_stride;
  std::vector<double> obs(static_cast<size_t>(na * stride));
  for (size_t k = 0; k < obs.size(); ++k) obs[k] = std::sin(static_cast<double>(k));
  std::vector<double> x(static_cast<size_t>(2 * na)), y(x.size()), z(x.size());
  a.act(obs.data(), x.data(), false);
  a.act(obs.data(), y.data(), false);
  EXPECT_EQ(x, y);
  a.act(obs.data(), z.data(), true);
  EXPECT_NE(x, z) << "exploration adds noise";
  for (double v : z) {
    EXPECT_GE(v, -1.0);
    EXPECT_LE(v, 1.0);
  }
  // Exploring act() calls do not shift training: a and b train identically.
  const auto ma = train_collect(a, 8);
  const auto mb = train_collect(b, 8);
  expect_same_metrics(ma, mb);
}

TEST(TrainerConfigValidation, RejectsBadFieldsByName) {
  TrainerConfig c = small_trainer();
  c.batch_size = 0;
  try {
    Trainer t(small_world(), c);
    ADD_FAILURE() << "batch_size 0 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("batch_size"), std::string::npos) << e.what();
  }
  c = small_trainer();
  c.replay_capacity = 10;  // < batch_size
  try {
    Trainer t(small_world(), c);
    ADD_FAILURE() << "replay_capacity < batch_size accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("replay_capacity"), std::string::npos) << e.what();
  }
}


// ---------------------------------------------------------------------------------------------
// The stop poll (Trainer::set_stop_poll): finer-grained than the episode callback, and without a
// request it changes nothing.

// Polled at every check (poll_seconds 0) and never finishing a partial episode (grace 0): the
// n-th check asks to stop.
StopTiming every_check() { return StopTiming{0.0, 0.0}; }

// Trains `episodes` with the poll stopping at its n-th check, then (poll cleared) on to the same
// total; returns every reported episode. `paused_between_rounds`: the stop left update rounds due.
std::vector<EpisodeMetrics> train_with_pause(Trainer& t, int64_t episodes, int64_t n, bool& paused_mid,
                                             bool& paused_between_rounds) {
  int64_t checks = 0;
  t.set_stop_poll([&] { return ++checks == n; }, every_check());
  std::vector<EpisodeMetrics> out = train_collect(t, episodes);
  EXPECT_TRUE(t.stopped_by_poll()) << "check " << n;
  EXPECT_LT(t.episodes(), episodes);
  paused_mid = t.mid_episode();
  paused_between_rounds = paused_mid && t.learner().update_ready();
  t.set_stop_poll({});
  const auto rest = train_collect(t, episodes - t.episodes());
  EXPECT_FALSE(t.stopped_by_poll());
  out.insert(out.end(), rest.begin(), rest.end());
  return out;
}

TEST(TrainerStop, APauseMidEpisodeThenTrainingOnIsBitIdenticalToAnUninterruptedRun) {
  TrainerConfig cfg = small_trainer();
  cfg.update_every = 2;  // 2 update rounds per vector step (4 worlds) once learning started
  const int64_t episodes = 24;
  Trainer whole(small_world(), cfg);
  const auto m_whole = train_collect(whole, episodes);
  ASSERT_GT(whole.update_rounds(), 100);
  // Which checks fall between update rounds (rounds due) and which between vector steps.
  std::vector<int64_t> at_round, at_step;
  {
    Trainer probe(small_world(), cfg);
    int64_t checks = 0;
    probe.set_stop_poll([&] {
      (probe.learner().update_ready() ? at_round : at_step).push_back(++checks);
      return false;
    }, every_check());
    train_collect(probe, episodes);
  }
  ASSERT_GT(at_round.size(), 100u);
  ASSERT_GT(at_step.size(), 100u);
  const std::vector<int64_t> picks = {at_step[0],     at_step[5],      at_step[at_step.size() / 2],
                                      at_step.back(), at_round[0],     at_round[1],
                                      at_round[at_round.size() / 2 + 1], at_round.back()};
  int between_rounds = 0, between_steps = 0;
  for (const int64_t n : picks) {
    SCOPED_TRACE("pause at check " + std::to_string(n));
    Trainer t(small_world(), cfg);
    bool mid = false, rounds = false;
    const auto m = train_with_pause(t, episodes, n, mid, rounds);
    between_rounds += rounds ? 1 : 0;
    between_steps += mid && !rounds ? 1 : 0;
    expect_same_metrics(m_whole, m);
    expect_same_learner(whole, t);
    expect_same_replay(replay_of(whole), replay_of(t));
    expect_same_worlds(whole, t);
    EXPECT_EQ(whole.counters().rng, t.counters().rng);
    EXPECT_EQ(whole.env_steps(), t.env_steps());
  }
  EXPECT_EQ(between_rounds, 4) << "pauses between update rounds";
  EXPECT_GE(between_steps, 2) << "pauses between vector steps, mid-episode";
}

TEST(TrainerStop, AStopAtABoundaryStopsThereAndAPollThatNeverStopsChangesNothing) {
  Trainer a(small_world(), small_trainer()), b(small_world(), small_trainer());
  a.set_stop_poll([] { return true; });
  EXPECT_TRUE(train_collect(a, 8).empty()) << "the first check is at the boundary: nothing runs";
  EXPECT_TRUE(a.stopped_by_poll());
  EXPECT_FALSE(a.mid_episode());
  int64_t polls = 0;
  a.set_stop_poll([&] { return ++polls < 0; }, every_check());
  const auto ma = train_collect(a, 40);
  const auto mb = train_collect(b, 40);
  EXPECT_GT(polls, 250);  // every vector step and update round
  EXPECT_FALSE(a.stopped_by_poll());
  expect_same_metrics(ma, mb);
  expect_same_learner(a, b);
}

TEST(TrainerStop, AStopNearTheEpisodeEndFinishesTheEpisode) {
  // The default timing: a stop asked mid-episode whose end is well under 0.5 s away (these
  // episodes take milliseconds) ends at that boundary, every world's episode reported.
  Trainer t(small_world(), small_trainer());
  train_collect(t, 4);
  t.set_stop_poll([&] { return t.env_steps() >= 4 * 25 + 4 * 10; }, StopTiming{0.0, kStopGraceSeconds});
  const auto m = train_collect(t, 400);
  EXPECT_TRUE(t.stopped_by_poll());
  EXPECT_FALSE(t.mid_episode());
  EXPECT_EQ(t.episodes(), 8);
  EXPECT_EQ(m.size(), 4u);
}

TEST(TrainerStop, APausedTrainerCannotBeCheckpointedButExportsItsPolicy) {
  TempDir dir;
  Trainer t(small_world(), small_trainer());
  int64_t checks = 0;
  t.set_stop_poll([&] { return ++checks == 10; }, every_check());
  train_collect(t, 8);
  ASSERT_TRUE(t.mid_episode());
  export_policy(t, dir.file("policy.safetensors"));
  EXPECT_TRUE(fs::exists(dir.file("policy.safetensors")));
  t.set_stop_poll({});
  train_collect(t, 4);
  EXPECT_FALSE(t.mid_episode());
  EXPECT_EQ(t.episodes(), 4);
}

}  // namespace
