// The batch of worlds: independent of the thread count, auto-reset, done flags, final_obs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "dener/core/error.hpp"
#include "dener/core/rng.hpp"
#include "dener/core/vecenv.hpp"

namespace {

using dener::core::Rng;
using dener::core::VecEnv;
using dener::core::VecEnvOptions;
using dener::core::VecStepOutput;
using dener::core::Vec2;
using dener::core::WorldConfig;
using dener::core::kMaxAccel;
using dener::core::kMaxAction;
using dener::core::kMinMass;

struct Trace {
  std::vector<double> obs, rewards;
  std::vector<uint8_t> done;
};

Trace run(int32_t threads, int32_t steps) {
  WorldConfig cfg;
  cfg.n_pursuers = 6;
  cfg.n_obstacles = 3;
  cfg.episode_length = 7;
  cfg.seed = 123;
  VecEnv env(cfg, VecEnvOptions{33, threads, true});
  const size_t obs_len = static_cast<size_t>(env.n_worlds()) * env.n_agents() * env.obs_stride();
  std::vector<double> obs(obs_len), rewards(static_cast<size_t>(env.n_worlds()) * env.n_agents());
  std::vector<uint8_t> done(static_cast<size_t>(env.n_worlds()));
  Trace t;
  env.reset(5, obs.data());
  t.obs = obs;
  Rng rng(77);
  std::vector<double> u(static_cast<size_t>(env.n_worlds()) * env.n_agents() * 2);
  for (int s = 0; s < steps; ++s) {
    for (double& x : u) x = rng.uniform(-1, 1);
    env.step(u.data(), VecStepOutput{obs.data(), rewards.data(), nullptr, done.data(), nullptr});
    t.obs.insert(t.obs.end(), obs.begin(), obs.end());
    t.rewards.insert(t.rewards.end(), rewards.begin(), rewards.end());
    t.done.insert(t.done.end(), done.begin(), done.end());
  }
  return t;
}

TEST(VecEnv, ResultsDoNotDependOnTheThreadCount) {
  const Trace one = run(1, 20), two = run(2, 20), three = run(3, 20);
  EXPECT_EQ(one.obs, two.obs);  // bit for bit
  EXPECT_EQ(one.rewards, two.rewards);
  EXPECT_EQ(one.obs, three.obs);
  EXPECT_EQ(one.done, three.done);
}

// A step is the trainer's hot path: on one thread or a pool, with every output and the
// auto-resets (episode_length 7 over 20 steps), it allocates nothing once the vecenv exists.
TEST(VecEnv, StepAllocatesNothingOnAnyThreadCount) {
  if (!dener_test::alloc_counter_available()) GTEST_SKIP() << "no allocation counter on this platform";
  for (int32_t threads : {1, 2}) {
    WorldConfig cfg;
    cfg.n_pursuers = 6;
    cfg.n_obstacles = 3;
    cfg.episode_length = 7;
    VecEnv env(cfg, VecEnvOptions{33, threads, true});
    const size_t worlds = static_cast<size_t>(env.n_worlds()), agents = static_cast<size_t>(env.n_agents());
    std::vector<double> obs(worlds * agents * env.obs_stride()), final_obs(obs.size()), rewards(worlds * agents),
        terms(worlds * agents * dener::core::kRewardTerms), u(worlds * agents * 2, 0.25);
    std::vector<uint8_t> done(worlds);
    const VecStepOutput out{obs.data(), rewards.data(), terms.data(), done.data(), final_obs.data()};
    env.reset(5, obs.data());
    env.step(u.data(), out);  // the pool's threads have run once
    const int64_t allocations = dener_test::allocations_during([&] {
      for (int s = 0; s < 20; ++s) env.step(u.data(), out);
    });
    EXPECT_EQ(allocations, 0) << threads << " thread(s), " << dener_test::alloc_counter_kind();
  }
}

TEST(VecEnv, WorldsDrawDifferentEpisodes) {
  const Trace t = run(2, 0);
  WorldConfig cfg;
  cfg.n_pursuers = 6;
  cfg.n_obstacles = 3;
  const size_t per_world = t.obs.size() / 33;
  EXPECT_NE(std::vector<double>(t.obs.begin(), t.obs.begin() + per_world),
            std::vector<double>(t.obs.begin() + per_world, t.obs.begin() + 2 * per_world));
}

TEST(VecEnv, AutoResetsAtEpisodeLengthAndReportsFinalObs) {
  WorldConfig cfg;
  cfg.episode_length = 3;
  VecEnv env(cfg, VecEnvOptions{4, 2, true});
  const size_t obs_len = static_cast<size_t>(env.n_worlds()) * env.n_agents() * env.obs_stride();
  std::vector<double> obs(obs_len), final_obs(obs_len);
  std::vector<uint8_t> done(4);
  env.reset(1, obs.data());
  std::vector<double> u(static_cast<size_t>(4 * env.n_agents() * 2), 0.5);
  for (int s = 1; s <= 6; ++s) {
    env.step(u.data(), VecStepOutput{obs.data(), nullptr, nullptr, done.data(), final_obs.data()});
    const bool end = s % 3 == 0;
    for (int b = 0; b < 4; ++b) EXPECT_EQ(done[b], end ? 1 : 0) << "step " << s;
    if (end) {
      EXPECT_NE(obs, final_obs);  // obs is the next episode's start
      EXPECT_EQ(env.world(0).steps(), 0);
    } else {
      EXPECT_EQ(obs, final_obs);
    }
  }
  EXPECT_EQ(env.world(2).episode(), 2);
}

// The vectorised check in front of the per-action one: one bad value (NaN, infinite, past the
// bound by an ulp) anywhere in arrays of every length around the vector widths is seen, and
// the bound itself (either sign) is not bad.
TEST(VecEnv, AllWithinSeesOneBadValueAtAnyPosition) {
  using dener::core::all_within;
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity(),
                        std::nextafter(kMaxAction, 2 * kMaxAction), -std::nextafter(kMaxAction, 2 * kMaxAction)};
  for (size_t n = 0; n <= 70; ++n) {
    std::vector<double> v(n, -kMaxAction);
    for (size_t i = 0; i < n; i += 2) v[i] = kMaxAction;
    ASSERT_TRUE(all_within(v.data(), n, kMaxAction)) << "n " << n;
    for (size_t i = 0; i < n; ++i)
      for (double b : bad) {
        const double keep = v[i];
        v[i] = b;
        ASSERT_FALSE(all_within(v.data(), n, kMaxAction)) << "n " << n << ", v[" << i << "] = " << b;
        v[i] = keep;
      }
  }
}

TEST(VecEnv, NonFiniteActionMovesNoWorld) {
  WorldConfig cfg;
  VecEnv env(cfg, VecEnvOptions{3, 2, true});
  std::vector<double> u(static_cast<size_t>(3 * env.n_agents() * 2), 0.1);
  u.back() = std::numeric_limits<double>::quiet_NaN();
  const auto before = env.world(0).positions();
  EXPECT_THROW(env.step(u.data(), VecStepOutput{}), dener::core::Error);
  EXPECT_EQ(env.world(0).steps(), 0);
  EXPECT_EQ(env.world(0).positions()[0].x, before[0].x);
}

// Issue 12: a step that one world refused left the batch's other worlds already stepped. Every
// action is checked before any world steps, and within the action bound no world's step fails.
TEST(VecEnv, AnOutOfBoundActionInTheLastWorldMovesNoWorld) {
  WorldConfig cfg = {};
  cfg.mass = kMinMass;  // the most sensitive physics the bounds allow
  cfg.pursuer_accel = cfg.evader_accel = kMaxAccel;
  VecEnv env(cfg, VecEnvOptions{4, 2, true});
  std::vector<double> u(static_cast<size_t>(4 * env.n_agents() * 2), 0.5);
  u.back() = 1e300;
  std::vector<std::vector<Vec2>> before;
  for (int32_t b = 0; b < env.n_worlds(); ++b) before.push_back(env.world(b).positions());
  try {
    env.step(u.data(), VecStepOutput{});
    ADD_FAILURE() << "an action of 1e300 was taken";
  } catch (const dener::core::Error& e) {
    EXPECT_EQ(e.code(), dener::core::Errc::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("world 3"), std::string::npos) << e.what();
  }
  for (int32_t b = 0; b < env.n_worlds(); ++b) {
    EXPECT_EQ(env.world(b).steps(), 0) << "world " << b;
    for (size_t i = 0; i < before[static_cast<size_t>(b)].size(); ++i)
      EXPECT_EQ(env.world(b).positions()[i].x, before[static_cast<size_t>(b)][i].x) << "world " << b;
  }
  u.back() = kMaxAction;  // the bound itself steps every world, finitely
  env.step(u.data(), VecStepOutput{});
  for (int32_t b = 0; b < env.n_worlds(); ++b) {
    EXPECT_EQ(env.world(b).steps(), 1);
    for (const Vec2& p : env.world(b).positions()) EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y));
  }
}

}  // namespace
