// dener.hpp: VecEnv (determinism across thread counts, auto-reset, errors) and borrowed worlds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "dener/dener.hpp"
#include "expect.hpp"

namespace {

using dener_test::Contains;
using dener_test::expect_error;

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

template <class T>
bool same_bits(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

size_t sz(int64_t n) { return static_cast<size_t>(n); }

// The chase heuristic on MPE observations: a pursuer pushes toward the evader (the last agent,
// so the last "other agent" entry of its observation), the evader away from its nearest pursuer.
void chase(const dener_world_info& info, int32_t n_worlds, const std::vector<double>& obs, std::vector<double>& u) {
  const size_t A = sz(info.n_agents), P = sz(info.n_pursuers), M = sz(info.n_obstacles);
  const size_t stride = sz(info.obs_stride);
  const size_t others = 4 + 2 * M;  // first "other agent" entry
  for (size_t b = 0; b < sz(n_worlds); ++b) {
    for (size_t a = 0; a < A; ++a) {
      const double* o = &obs[(b * A + a) * stride];
      double dx = 0.0, dy = 0.0, sign = 1.0;
      if (a < P) {
        dx = o[others + 2 * (A - 2)];
        dy = o[others + 2 * (A - 2) + 1];
      } else {
        double best = std::numeric_limits<double>::infinity();
        for (size_t j = 0; j < P; ++j) {
          const double d = std::hypot(o[others + 2 * j], o[others + 2 * j + 1]);
          if (d < best) {
            best = d;
            dx = o[others + 2 * j];
            dy = o[others + 2 * j + 1];
          }
        }
        sign = -1.0;
      }
      const double len = std::hypot(dx, dy) + 1e-9;
      u[(b * A + a) * 2] = sign * dx / len;
      u[(b * A + a) * 2 + 1] = sign * dy / len;
    }
  }
}

// Every output of every step of one run, concatenated.
struct Recording {
  std::vector<double> obs, rewards, terms, final_obs;
  std::vector<uint8_t> done;
};

constexpr int32_t kWorlds = 8;
constexpr int kSteps = 60;
constexpr uint64_t kSeed = 2024;

Recording record(int32_t n_threads, uint64_t seed = kSeed) {
  dener::WorldConfig cfg;
  cfg->n_pursuers = 4;
  cfg->n_obstacles = 3;
  dener::VecEnvConfig vc;
  vc->n_worlds = kWorlds;
  vc->n_threads = n_threads;
  vc->auto_reset = 1;
  dener::VecEnv env(cfg, vc);
  const dener_world_info info = env.info();
  const size_t A = sz(info.n_agents), B = kWorlds;
  std::vector<double> obs(B * A * sz(info.obs_stride)), final_obs(obs.size());
  std::vector<double> rewards(B * A), terms(B * A * DENER_TERM_COUNT), u(B * A * 2);
  std::vector<uint8_t> done(B);

  Recording r;
  env.reset(seed, obs);
  r.obs = obs;
  for (int t = 0; t < kSteps; ++t) {
    chase(info, kWorlds, obs, u);
    env.step(u, {.obs = obs, .rewards = rewards, .terms = terms, .done = done, .final_obs = final_obs});
    r.obs.insert(r.obs.end(), obs.begin(), obs.end());
    r.rewards.insert(r.rewards.end(), rewards.begin(), rewards.end());
    r.terms.insert(r.terms.end(), terms.begin(), terms.end());
    r.done.insert(r.done.end(), done.begin(), done.end());
    r.final_obs.insert(r.final_obs.end(), final_obs.begin(), final_obs.end());
  }
  return r;
}

TEST(CppVecEnv, SameSeedGivesBitIdenticalResultsForOneAndTwoThreads) {
  const Recording one = record(1);
  const Recording two = record(2);
  const Recording automatic = record(0);
  EXPECT_TRUE(same_bits(one.obs, two.obs));
  EXPECT_TRUE(same_bits(one.rewards, two.rewards));
  EXPECT_TRUE(same_bits(one.terms, two.terms));
  EXPECT_TRUE(same_bits(one.done, two.done));
  EXPECT_TRUE(same_bits(one.final_obs, two.final_obs));
  EXPECT_TRUE(same_bits(one.obs, automatic.obs));
  EXPECT_TRUE(same_bits(one.rewards, automatic.rewards));

  // The comparison means something: the run moves, the worlds differ, and so do other seeds.
  EXPECT_FALSE(same_bits(std::vector<double>(one.obs.begin(), one.obs.begin() + 100),
                         std::vector<double>(one.obs.end() - 100, one.obs.end())));
  const size_t world_obs = one.obs.size() / (kSteps + 1) / kWorlds;
  EXPECT_FALSE(same_bits(std::span<const double>(one.obs).subspan(0, world_obs),
                         std::span<const double>(one.obs).subspan(world_obs, world_obs)));
  EXPECT_FALSE(same_bits(one.obs, record(1, kSeed + 1).obs));
}

TEST(CppVecEnv, AutoResetEndsEpisodesAtTheEpisodeLength) {
  const Recording r = record(2);
  const size_t per_step = r.final_obs.size() / kSteps;  // one step's obs of all worlds
  for (int t = 0; t < kSteps; ++t) {
    const bool end = (t + 1) % 25 == 0;  // default episode_length 25: steps 25 and 50
    const auto obs = std::span<const double>(r.obs).subspan(sz(t + 1) * per_step, per_step);
    const auto fin = std::span<const double>(r.final_obs).subspan(sz(t) * per_step, per_step);
    for (size_t b = 0; b < kWorlds; ++b) {
      EXPECT_EQ(r.done[sz(t) * kWorlds + b], end ? 1 : 0) << "step " << t << " world " << b;
      const size_t w = per_step / kWorlds;
      // Without a reset the returned observation is the final one; with one it is not.
      EXPECT_EQ(same_bits(obs.subspan(b * w, w), fin.subspan(b * w, w)), !end) << "step " << t << " world " << b;
    }
  }
}

TEST(CppVecEnv, RewardsAreTheSumOfTheTerms) {
  const Recording r = record(2);
  ASSERT_EQ(r.terms.size(), r.rewards.size() * DENER_TERM_COUNT);
  bool any_nonzero = false;
  for (size_t i = 0; i < r.rewards.size(); ++i) {
    double sum = 0.0;
    for (size_t k = 0; k < DENER_TERM_COUNT; ++k) sum += r.terms[i * DENER_TERM_COUNT + k];
    EXPECT_NEAR(r.rewards[i], sum, 1e-12 * (1.0 + std::abs(sum))) << i;
    any_nonzero = any_nonzero || r.rewards[i] != 0.0;
  }
  EXPECT_TRUE(any_nonzero);
}

TEST(CppVecEnv, OutputsAreOptionalAndChecked) {
  dener::VecEnvConfig vc;
  vc->n_worlds = 3;
  vc->n_threads = 1;
  dener::VecEnv env(dener::WorldConfig{}, vc);
  EXPECT_EQ(env.n_worlds(), 3);
  const dener_world_info info = env.info();
  const size_t A = sz(info.n_agents), B = 3;
  const std::vector<double> u(B * A * 2, 0.1);

  env.reset(1);       // no observation buffer: NULL
  env.step(u);        // no outputs at all
  EXPECT_EQ(env.info().steps, 1);

  std::vector<double> rewards(B * A - 1);
  dener::Error e = expect_error([&] { env.step(u, {.rewards = rewards}); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);
  EXPECT_TRUE(Contains(e.what(), "rewards"));
  EXPECT_EQ(env.info().steps, 1);  // nothing stepped

  std::vector<uint8_t> done(B - 1);
  EXPECT_EQ(expect_error([&] { env.step(u, {.done = done}); }).status(), DENER_ERR_BUFFER_TOO_SMALL);

  const std::vector<double> short_u(u.size() - 1, 0.1);
  e = expect_error([&] { env.step(short_u); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);
  EXPECT_TRUE(Contains(e.what(), "actions"));
  EXPECT_EQ(expect_error([&] { env.step({}); }).status(), DENER_ERR_BUFFER_TOO_SMALL);

  std::vector<double> nan_u = u;
  nan_u[5] = std::nan("");
  EXPECT_EQ(expect_error([&] { env.step(nan_u); }).status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(env.info().steps, 1);

  std::vector<double> obs(B * A * sz(info.obs_stride) - 1);
  e = expect_error([&] { env.reset(1, obs); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);
  EXPECT_TRUE(Contains(e.what(), "obs"));
  EXPECT_EQ(env.info().steps, 1);  // not reset
}

TEST(CppVecEnv, BadConfigsThrow) {
  dener::VecEnvConfig vc;
  vc->n_worlds = 0;
  dener::Error e = expect_error([&] { dener::VecEnv env(dener::WorldConfig{}, vc); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_TRUE(Contains(e.what(), "n_worlds"));

  dener::WorldConfig wc;
  wc->pursuer_radius = -1.0;
  e = expect_error([&] { dener::VecEnv env(wc); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_TRUE(Contains(e.what(), "pursuer_radius"));
}

// ---------------------------------------------------------------------------------------------
// Borrowed worlds
// ---------------------------------------------------------------------------------------------

TEST(CppVecEnvWorld, ViewsSeeEachWorldsSliceOfTheBatch) {
  dener::VecEnvConfig vc;
  vc->n_worlds = 4;
  vc->n_threads = 2;
  dener::VecEnv env(dener::WorldConfig{}, vc);
  const dener_world_info info = env.info();
  const size_t A = sz(info.n_agents), B = 4, row = A * sz(info.obs_stride);
  std::vector<double> obs(B * row), rewards(B * A), u(B * A * 2, 0.6);
  env.reset(77, obs);

  for (int32_t b = 0; b < 4; ++b) {
    const dener::WorldView w = env.world(b);
    ASSERT_TRUE(w);
    EXPECT_EQ(w.info().n_agents, info.n_agents);
    EXPECT_TRUE(same_bits(w.observe(), std::vector<double>(obs.begin() + static_cast<std::ptrdiff_t>(sz(b) * row),
                                                           obs.begin() + static_cast<std::ptrdiff_t>(sz(b + 1) * row))))
        << "world " << b;
  }

  env.step(u, {.obs = obs, .rewards = rewards});
  for (int32_t b = 0; b < 4; ++b) {
    const dener::WorldView w = env.world(b);
    EXPECT_EQ(w.info().steps, 1);
    EXPECT_TRUE(same_bits(w.rewards(), std::vector<double>(rewards.begin() + static_cast<std::ptrdiff_t>(sz(b) * A),
                                                           rewards.begin() + static_cast<std::ptrdiff_t>(sz(b + 1) * A))))
        << "world " << b;
    EXPECT_EQ(w.network_stats().n_edges, static_cast<int64_t>(w.neighbours().indices.size()));
  }
}

TEST(CppVecEnvWorld, AViewChangesTheEnvsWorldAndDestroysNothing) {
  dener::VecEnvConfig vc;
  vc->n_worlds = 4;
  vc->n_threads = 1;
  dener::VecEnv env(dener::WorldConfig{}, vc);
  const dener_world_info info = env.info();
  const size_t A = sz(info.n_agents), B = 4, row = A * sz(info.obs_stride);
  EXPECT_EQ(env.world(2).get(), env.world(2).get());
  EXPECT_NE(env.world(1).get(), env.world(2).get());

  // Park world 2's agents far apart at rest; with zero actions they stay where they are.
  const std::vector<double> pos{-3.0, -3.0, 3.0, -3.0, -3.0, 3.0, 3.0, 3.0};
  {
    dener::WorldView w = env.world(2);
    w.set_state(pos, std::vector<double>(pos.size(), 0.0));
  }  // the view goes; the world stays
  std::vector<double> final_obs(B * row);
  env.step(std::vector<double>(B * A * 2, 0.0), {.final_obs = final_obs});
  for (size_t a = 0; a < A; ++a) {
    EXPECT_EQ(final_obs[2 * row + a * sz(info.obs_stride) + 2], pos[2 * a]) << "agent " << a;
    EXPECT_EQ(final_obs[2 * row + a * sz(info.obs_stride) + 3], pos[2 * a + 1]) << "agent " << a;
  }
  EXPECT_TRUE(same_bits(env.world(2).get_state().agent_pos, pos));
  EXPECT_NE(final_obs[1 * row + 2], pos[0]);  // another world was not touched

  EXPECT_EQ(expect_error([&] { (void)env.world(4); }).status(), DENER_ERR_INVALID_ARGUMENT);
  const dener::Error e = expect_error([&] { (void)env.world(-1); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_TRUE(Contains(e.what(), "b = -1"));
}

}  // namespace
