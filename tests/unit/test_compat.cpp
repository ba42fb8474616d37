// Files written by earlier versions keep loading (tests/data/compat/<version>/README.md says
// how each was made and what that version printed for it). Never regenerate those files.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "dener/core/learn/checkpoint.hpp"
#include "dener/core/learn/policy.hpp"
#include "dener/core/world.hpp"
#include "temp_dir.hpp"

namespace {

using namespace dener::core;
using namespace dener::core::learn;

const std::string kV010 = std::string(DENER_TEST_DATA_DIR) + "/compat/v0.1.0/";

// quick_knn's world, as its config.toml states (independent of the loader under test).
void expect_quick_knn_world(const WorldConfig& w) {
  EXPECT_EQ(w.n_pursuers, 3);
  EXPECT_EQ(w.n_evaders, 1);
  EXPECT_EQ(w.n_obstacles, 2);
  EXPECT_EQ(w.arena_half_size, 1.0);
  EXPECT_EQ(w.episode_length, 25);
  EXPECT_EQ(w.obs_mode, ObsMode::mpe);
  EXPECT_EQ(w.reward_mode, RewardMode::dener);
  EXPECT_EQ(w.protocol, Protocol::knn);
  EXPECT_EQ(w.knn_k, 2);
  EXPECT_EQ(w.np_weights[1], 0.7);
  // 0.1.0 had no integration key: the file loads with the default, openai's order.
  EXPECT_EQ(w.integration, Integration::openai);
}

struct Distances {
  double min = 0, mean = 0, max = 0;
};

// `dener eval POLICY --episodes n --seed s` as 0.1.0 computed it: episode k from
// reset_seeded(s + k), every agent on its own observation, per-step statistics after each
// step averaged over the episode, then the mean over episodes.
Distances evaluate(Policy& p, int n, uint64_t seed) {
  World w(p.world_config());
  std::vector<double> obs(static_cast<size_t>(w.n_agents() * w.obs_stride())), u(2 * static_cast<size_t>(w.n_agents()));
  Distances d;
  for (int k = 0; k < n; ++k) {
    w.reset_seeded(seed + static_cast<uint64_t>(k));
    double mn = 0, me = 0, mx = 0;
    for (int32_t t = 0; t < w.config().episode_length; ++t) {
      w.observe(obs.data(), w.obs_stride());
      for (int32_t a = 0; a < w.n_agents(); ++a)
        p.act(a, obs.data() + static_cast<size_t>(a * w.obs_stride()), u.data() + 2 * static_cast<size_t>(a));
      w.step(u.data());
      const StepStats s = step_stats(w);
      mn += s.dist_min;
      me += s.dist_mean;
      mx += s.dist_max;
    }
    const double inv_t = 1.0 / w.config().episode_length;
    d.min += mn * inv_t / n;
    d.mean += me * inv_t / n;
    d.max += mx * inv_t / n;
  }
  return d;
}

TEST(Compat010, PolicyFileLoadsAndActsAs010Did) {
  Policy p = Policy::load(kV010 + "policy.safetensors");
  expect_quick_knn_world(p.world_config());
  ASSERT_EQ(p.n_agents(), 4);
  const Distances d = evaluate(p, 3, 7);
  // What dener 0.1.0 printed for this file (README.md beside it); the same arithmetic, so only
  // the summation order could move the last bits.
  EXPECT_NEAR(d.min, 0.5203527919034384, 1e-12);
  EXPECT_NEAR(d.mean, 1.089430935161946, 1e-12);
  EXPECT_NEAR(d.max, 1.8515876588568245, 1e-12);
}

TEST(Compat010, CheckpointLoadsResumesAndSavesAgain) {
  const auto t = load_checkpoint(kV010 + "checkpoint.safetensors");
  expect_quick_knn_world(t->world_config());
  EXPECT_EQ(t->config().n_worlds, 4);
  EXPECT_EQ(t->config().learning_starts, 12800);
  EXPECT_EQ(t->config().algorithm, Algorithm::maddpg);  // a key 0.1.0 did not write
  EXPECT_EQ(t->episodes(), 4);
  EXPECT_EQ(t->env_steps(), 100);
  EXPECT_EQ(t->update_rounds(), 0);
  // The checkpoint's actors are the policy file's.
  Policy from_ckpt = Policy::load(kV010 + "checkpoint.safetensors");
  Policy from_policy = Policy::load(kV010 + "policy.safetensors");
  const Distances a = evaluate(from_ckpt, 2, 11), b = evaluate(from_policy, 2, 11);
  EXPECT_EQ(a.mean, b.mean);
  // Training goes on from it, and what this version saves loads again.
  t->train(4, nullptr);
  EXPECT_EQ(t->episodes(), 8);
  EXPECT_EQ(t->env_steps(), 200);
  dener::test::TempDir dir;
  save_checkpoint(*t, dir.file("again.safetensors"), true);
  EXPECT_EQ(load_checkpoint(dir.file("again.safetensors"))->env_steps(), 200);
}

}  // namespace
