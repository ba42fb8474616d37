// dener.hpp: versions, errors, RAII of World, and the World/WorldView calls.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dener/dener.hpp"
#include "expect.hpp"

// The wrapper's users see only the C ABI; the library's internals must not be reachable.
#if __has_include("dener/core/world.hpp")
#error "dener/core headers are on the include path of a dener::cpp user"
#endif

namespace {

using dener_test::Contains;
using dener_test::expect_error;

// Whether `text` contains `part`, with the text in the failure message.
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// Pursuers push toward the evader, the evader away from pursuer 0, from the true state.
std::vector<double> chase(const dener::State& s, int32_t n_pursuers, int32_t n_agents) {
  std::vector<double> u(static_cast<size_t>(n_agents) * 2, 0.0);
  const size_t ev = static_cast<size_t>(n_pursuers) * 2;
  for (size_t a = 0; a < static_cast<size_t>(n_agents); ++a) {
    const size_t target = a < static_cast<size_t>(n_pursuers) ? ev : 0;
    const double dx = s.agent_pos[target] - s.agent_pos[2 * a], dy = s.agent_pos[target + 1] - s.agent_pos[2 * a + 1];
    const double sign = a < static_cast<size_t>(n_pursuers) ? 1.0 : -1.0;
    const double len = std::hypot(dx, dy) + 1e-9;
    u[2 * a] = sign * dx / len;
    u[2 * a + 1] = sign * dy / len;
  }
  return u;
}

// ---------------------------------------------------------------------------------------------
// Versions and errors
// ---------------------------------------------------------------------------------------------

TEST(CppVersion, MatchesTheHeader) {
  EXPECT_EQ(dener::version(), DENER_VERSION);
  EXPECT_EQ(dener::abi_version(), DENER_ABI_VERSION);
  EXPECT_NO_THROW(dener::check_abi());
}

TEST(CppVersion, CheckAbiThrowsOnAMismatch) {
  const dener::Error e = expect_error([] { dener::check_abi(DENER_ABI_VERSION + 1); });
  EXPECT_EQ(e.status(), DENER_ERR_STATE);
  EXPECT_TRUE(Contains(e.what(), "ABI version " + std::to_string(DENER_ABI_VERSION + 1)));
}

TEST(CppError, CheckPassesOkAndThrowsTheStatusOtherwise) {
  EXPECT_NO_THROW(dener::check(DENER_OK));
  const dener::Error e = expect_error([] { dener::check(DENER_ERR_IO); });
  EXPECT_EQ(e.status(), DENER_ERR_IO);
  EXPECT_STREQ(e.status_name(), "DENER_ERR_IO");
  // Not after a failed call, so the message falls back to the status name.
  EXPECT_STREQ(e.what(), "DENER_ERR_IO");
}

TEST(CppError, ZeroPursuersIsAnInvalidArgumentNamingTheField) {
  dener::WorldConfig cfg;
  cfg->n_pursuers = 0;
  const dener::Error e = expect_error([&] { dener::World w(cfg); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_STREQ(e.status_name(), "DENER_ERR_INVALID_ARGUMENT");
  EXPECT_TRUE(Contains(e.what(), "n_pursuers"));
  EXPECT_TRUE(Contains(e.what(), "dener_world_create"));

  const dener::Error v = expect_error([&] { cfg.validate(); });
  EXPECT_EQ(v.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_TRUE(Contains(v.what(), "n_pursuers"));

  // It is a std::runtime_error, so generic handlers see it too.
  EXPECT_THROW(dener::World w(cfg), std::runtime_error);
}

TEST(CppError, TooSmallSpansAreReportedAndChangeNothing) {
  dener::World w{dener::WorldConfig{}};
  const dener_world_info info = w.info();
  const size_t n_obs = static_cast<size_t>(info.n_agents) * static_cast<size_t>(info.obs_stride);

  std::vector<double> obs(n_obs - 1);
  dener::Error e = expect_error([&] { w.observe(obs); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);
  EXPECT_TRUE(Contains(e.what(), "obs"));

  std::vector<double> actions(static_cast<size_t>(info.n_agents) * 2 - 1, 0.5);
  e = expect_error([&] { w.step(actions); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);
  EXPECT_TRUE(Contains(e.what(), "actions"));
  EXPECT_EQ(w.info().steps, 0);

  // An empty span is "too small", not "NULL".
  e = expect_error([&] { w.step({}); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);
  e = expect_error([&] { w.rewards(std::span<double>{}); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);

  std::vector<double> terms(static_cast<size_t>(info.n_agents) * DENER_TERM_COUNT - 1);
  e = expect_error([&] { w.reward_terms(terms); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);

  const dener::State before = w.get_state();
  std::vector<double> short_pos(before.agent_pos.size() - 1, 0.0);
  e = expect_error([&] { w.set_state(short_pos); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);
  EXPECT_TRUE(Contains(e.what(), "agent_pos"));
  EXPECT_TRUE(same_bits(w.get_state().agent_pos, before.agent_pos));
}

TEST(CppError, BadValuesAreRejectedWithoutChangingTheWorld) {
  dener::World w{dener::WorldConfig{}};
  const dener::State before = w.get_state();
  dener::State bad = before;
  bad.agent_vel[1] = std::nan("");
  const dener::Error e = expect_error([&] { w.set_state(bad); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
  const dener::State after = w.get_state();
  EXPECT_TRUE(same_bits(after.agent_pos, before.agent_pos));
  EXPECT_TRUE(same_bits(after.agent_vel, before.agent_vel));

  EXPECT_EQ(expect_error([&] { (void)w.obs_dim(-1); }).status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(expect_error([&] { (void)w.obs_dim(w.info().n_agents); }).status(), DENER_ERR_INVALID_ARGUMENT);
}

TEST(CppWorld, SetCountersMakesACopyThatContinuesIdentically) {
  dener::WorldConfig cfg;
  cfg->integration = DENER_INTEGRATION_MPE2;
  dener::World a(cfg);
  std::vector<double> u(8, 0.5);
  a.step(u);
  a.reset();
  a.step(u);
  dener::World b(a.config());
  b.set_state(a.get_state());
  const dener_world_info i = a.info();
  EXPECT_EQ(expect_error([&] { b.set_counters(i.steps, -1, i.rng_state); }).status(), DENER_ERR_INVALID_ARGUMENT);
  b.set_counters(i.steps, i.episode, i.rng_state);
  EXPECT_EQ(b.info().rng_state, i.rng_state);
  EXPECT_EQ(b.info().episode, 1);
  a.reset();
  b.reset();
  EXPECT_TRUE(same_bits(a.get_state().agent_pos, b.get_state().agent_pos));
}

// ---------------------------------------------------------------------------------------------
// Config
// ---------------------------------------------------------------------------------------------

TEST(CppConfig, StartsFromTheLibraryDefaults) {
  const dener::WorldConfig cfg;
  EXPECT_EQ(cfg->struct_size, sizeof(dener_world_config));
  EXPECT_EQ(cfg->n_pursuers, 3);
  EXPECT_EQ(cfg->n_evaders, 1);
  EXPECT_EQ(cfg->n_obstacles, 2);
  EXPECT_EQ(cfg->episode_length, 25);
  EXPECT_EQ(cfg.c().reward_mode, DENER_REWARD_DENER);
  EXPECT_NO_THROW(cfg.validate());

  const dener::VecEnvConfig vc;
  EXPECT_EQ(vc->struct_size, sizeof(dener_vecenv_config));
  EXPECT_EQ(vc->n_worlds, 1);
  EXPECT_EQ(vc->auto_reset, 1);
}

TEST(CppConfig, AWorldReportsTheConfigItWasMadeWith) {
  dener::WorldConfig cfg;
  cfg->n_pursuers = 5;
  cfg->n_obstacles = 4;
  cfg->seed = 1234;
  cfg->w_distance = 0.25;
  const dener::World w(cfg);
  const dener::WorldConfig back = w.config();
  EXPECT_EQ(back->n_pursuers, 5);
  EXPECT_EQ(back->n_obstacles, 4);
  EXPECT_EQ(back->seed, 1234u);
  EXPECT_EQ(back->w_distance, 0.25);

  const dener_world_info info = w.info();
  EXPECT_EQ(info.n_agents, 6);
  EXPECT_EQ(info.n_pursuers, 5);
  EXPECT_EQ(info.n_obstacles, 4);
  EXPECT_EQ(info.action_dim, 2);
  EXPECT_EQ(info.n_reward_terms, DENER_TERM_COUNT);
  // MPE layout: a pursuer sees 4 + 2M + 2(A-1) + 2E values, an evader 2 fewer.
  EXPECT_EQ(w.obs_dim(0), 4 + 8 + 10 + 2);
  EXPECT_EQ(w.obs_dim(5), 4 + 8 + 10);
  EXPECT_EQ(info.obs_dim_pursuer, w.obs_dim(0));
  EXPECT_EQ(info.obs_dim_evader, w.obs_dim(5));
  EXPECT_EQ(info.obs_stride, w.obs_dim(0));
}

TEST(CppConfig, FieldsAreTheLibrarysReflectionInStructOrder) {
  const std::vector<dener_config_field_info> fields = dener::config_fields(DENER_CONFIG_WORLD);
  int32_t n = 0;
  dener::check(dener_config_field_count(DENER_CONFIG_WORLD, &n));
  ASSERT_EQ(fields.size(), static_cast<size_t>(n));
  uint32_t last_offset = 0;
  for (const dener_config_field_info& f : fields) {
    EXPECT_EQ(f.struct_size, sizeof(dener_config_field_info));
    EXPECT_GT(f.offset, last_offset) << f.name;  // struct order: after struct_size, ascending
    last_offset = f.offset;
  }
  EXPECT_STREQ(fields.front().name, "n_pursuers");
  EXPECT_EQ(fields.front().offset, offsetof(dener_world_config, n_pursuers));
  EXPECT_EQ(fields.front().value_type, DENER_FIELD_INT32);
  // Every kind has fields; an unknown kind is the library's error.
  for (int32_t kind = 0; kind < DENER_CONFIG_KIND_COUNT; ++kind)
    EXPECT_FALSE(dener::config_fields(static_cast<dener_config_kind>(kind)).empty()) << kind;
  const auto unknown = static_cast<dener_config_kind>(DENER_CONFIG_KIND_COUNT);
  const dener::Error e = expect_error([&] { dener::config_fields(unknown); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
}

// ---------------------------------------------------------------------------------------------
// RAII
// ---------------------------------------------------------------------------------------------

static_assert(!std::is_copy_constructible_v<dener::World>);
static_assert(!std::is_copy_assignable_v<dener::World>);
static_assert(std::is_nothrow_move_constructible_v<dener::World>);
static_assert(std::is_nothrow_move_assignable_v<dener::World>);
static_assert(!std::is_copy_constructible_v<dener::VecEnv>);
static_assert(std::is_nothrow_move_constructible_v<dener::VecEnv>);
static_assert(std::is_nothrow_move_assignable_v<dener::VecEnv>);
static_assert(std::is_copy_constructible_v<dener::WorldView>);
// A view of a temporary World would dangle at once, so it does not compile.
static_assert(!std::is_convertible_v<dener::World&&, dener::WorldView>);
static_assert(std::is_convertible_v<const dener::World&, dener::WorldView>);

TEST(CppRaii, MoveConstructionLeavesTheSourceEmpty) {
  dener::World a{dener::WorldConfig{}};
  dener_world* const handle = a.get();
  ASSERT_NE(handle, nullptr);
  a.reset();  // episode 1: state that must travel with the handle
  dener::World b(std::move(a));
  EXPECT_EQ(b.get(), handle);
  EXPECT_FALSE(a);  // NOLINT(bugprone-use-after-move): the moved-from state is the point
  EXPECT_EQ(a.get(), nullptr);
  EXPECT_TRUE(b);
  // The empty source reports a null handle instead of crashing.
  EXPECT_EQ(expect_error([&] { (void)a.info(); }).status(), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(b.info().episode, 1);
}

TEST(CppRaii, MoveAssignmentReplacesTheTargetAndEmptiesTheSource) {
  dener::WorldConfig small;
  small->n_pursuers = 2;
  dener::World a{dener::WorldConfig{}};
  dener::World b{small};
  dener_world* const handle = a.get();
  b = std::move(a);  // b's old world is destroyed here (ASan would flag a leak or a reuse)
  EXPECT_EQ(b.get(), handle);
  EXPECT_EQ(b.info().n_pursuers, 3);
  EXPECT_EQ(a.get(), nullptr);  // NOLINT(bugprone-use-after-move)

  // Self-move keeps the world.
  dener::World& self = b;
  b = std::move(self);
  EXPECT_EQ(b.get(), handle);
  EXPECT_EQ(b.info().n_pursuers, 3);
}

TEST(CppRaii, TheMovedToWorldOutlivesTheSource) {
  dener::World outer{dener::WorldConfig{}};
  {
    dener::World inner{dener::WorldConfig{}};
    inner.reset();
    outer = std::move(inner);
  }  // inner's destructor must not destroy the world outer now owns
  const std::vector<double> actions(static_cast<size_t>(outer.info().n_agents) * 2, 0.3);
  outer.step(actions);
  EXPECT_EQ(outer.info().steps, 1);
  EXPECT_EQ(outer.info().episode, 1);
}

TEST(CppRaii, ReleaseAndAdoptTransferOwnership) {
  dener::World a{dener::WorldConfig{}};
  dener_world* const raw = a.release();
  EXPECT_EQ(a.get(), nullptr);
  ASSERT_NE(raw, nullptr);
  const dener::World b = dener::World::adopt(raw);
  EXPECT_EQ(b.get(), raw);
  EXPECT_EQ(b.info().n_agents, 4);
}

TEST(CppRaii, VecEnvMoveLeavesTheSourceEmpty) {
  dener::VecEnvConfig vc;
  vc->n_worlds = 3;
  dener::VecEnv a(dener::WorldConfig{}, vc);
  dener_vecenv* const handle = a.get();
  dener::VecEnv b(std::move(a));
  EXPECT_EQ(b.get(), handle);
  EXPECT_EQ(a.get(), nullptr);  // NOLINT(bugprone-use-after-move)
  EXPECT_FALSE(a);
  EXPECT_EQ(b.n_worlds(), 3);
  EXPECT_EQ(expect_error([&] { (void)a.n_worlds(); }).status(), DENER_ERR_NULL_POINTER);

  dener::VecEnv c(dener::WorldConfig{});
  c = std::move(b);
  EXPECT_EQ(c.get(), handle);
  EXPECT_EQ(b.get(), nullptr);  // NOLINT(bugprone-use-after-move)
  EXPECT_EQ(c.n_worlds(), 3);
}

// ---------------------------------------------------------------------------------------------
// An episode
// ---------------------------------------------------------------------------------------------

TEST(CppWorld, RewardsAreTheSumOfTheTermsOverAnEpisode) {
  dener::WorldConfig cfg;
  cfg->n_pursuers = 4;
  cfg->seed = 5;
  dener::World w(cfg);
  const dener_world_info info = w.info();
  const auto n = static_cast<size_t>(info.n_agents);

  // After a reset the rewards are zero.
  for (double r : w.rewards()) EXPECT_EQ(r, 0.0);

  double distance_sum = 0.0;
  for (int32_t t = 0; t < info.episode_length; ++t) {
    w.step(chase(w.get_state(), info.n_pursuers, info.n_agents));
    const std::vector<double> rewards = w.rewards();
    const std::vector<double> terms = w.reward_terms();
    ASSERT_EQ(rewards.size(), n);
    ASSERT_EQ(terms.size(), n * DENER_TERM_COUNT);
    for (size_t a = 0; a < n; ++a) {
      double sum = 0.0;
      for (size_t k = 0; k < DENER_TERM_COUNT; ++k) sum += terms[a * DENER_TERM_COUNT + k];
      EXPECT_NEAR(rewards[a], sum, 1e-12 * (1.0 + std::abs(sum))) << "agent " << a << " step " << t;
    }
    // The distance term is the pursuers' shaping: strictly negative, zero for the evader.
    for (size_t a = 0; a < static_cast<size_t>(info.n_pursuers); ++a) {
      EXPECT_LT(terms[a * DENER_TERM_COUNT + DENER_TERM_DISTANCE], 0.0);
      distance_sum += terms[a * DENER_TERM_COUNT + DENER_TERM_DISTANCE];
    }
    EXPECT_EQ(terms[(n - 1) * DENER_TERM_COUNT + DENER_TERM_DISTANCE], 0.0);

    // The span-out forms give exactly what the vector forms give.
    std::vector<double> r2(n), t2(n * DENER_TERM_COUNT);
    w.rewards(r2);
    w.reward_terms(t2);
    EXPECT_TRUE(same_bits(r2, rewards));
    EXPECT_TRUE(same_bits(t2, terms));
  }
  EXPECT_EQ(w.info().steps, info.episode_length);
  EXPECT_LT(distance_sum, 0.0);
}

TEST(CppWorld, ObserveFillsRowsOfObsStride) {
  const dener::World w{dener::WorldConfig{}};
  const dener_world_info info = w.info();
  const std::vector<double> obs = w.observe();
  ASSERT_EQ(obs.size(), static_cast<size_t>(info.n_agents) * static_cast<size_t>(info.obs_stride));
  // A larger span is fine and only its prefix is written.
  std::vector<double> big(obs.size() + 3, -7.0);
  w.observe(big);
  EXPECT_TRUE(same_bits(std::vector<double>(big.begin(), big.begin() + static_cast<std::ptrdiff_t>(obs.size())), obs));
  EXPECT_EQ(big.back(), -7.0);
  // MPE layout: own velocity (zero after reset) then own position.
  const dener::State s = w.get_state();
  for (size_t a = 0; a < static_cast<size_t>(info.n_agents); ++a) {
    const size_t row = a * static_cast<size_t>(info.obs_stride);
    EXPECT_EQ(obs[row + 0], 0.0);
    EXPECT_EQ(obs[row + 1], 0.0);
    EXPECT_EQ(obs[row + 2], s.agent_pos[2 * a]);
    EXPECT_EQ(obs[row + 3], s.agent_pos[2 * a + 1]);
  }
  // The evader's row is zero-padded past its shorter observation.
  const size_t ev_row = static_cast<size_t>(info.n_agents - 1) * static_cast<size_t>(info.obs_stride);
  for (auto k = static_cast<size_t>(info.obs_dim_evader); k < static_cast<size_t>(info.obs_stride); ++k)
    EXPECT_EQ(obs[ev_row + k], 0.0);
}

// ---------------------------------------------------------------------------------------------
// State and seeds
// ---------------------------------------------------------------------------------------------

TEST(CppWorld, SetStateThenGetStateRoundTrips) {
  dener::World w{dener::WorldConfig{}};
  const std::vector<double> actions(static_cast<size_t>(w.info().n_agents) * 2, 0.7);
  w.step(actions);  // so that rewards are non-zero before set_state
  ASSERT_NE(w.rewards()[0], 0.0);

  dener::State s = w.get_state();
  ASSERT_EQ(s.agent_pos.size(), 8u);
  ASSERT_EQ(s.agent_vel.size(), 8u);
  ASSERT_EQ(s.obstacle_pos.size(), 4u);
  for (size_t i = 0; i < s.agent_pos.size(); ++i) {
    s.agent_pos[i] = 0.1 * static_cast<double>(i) - 0.35;
    s.agent_vel[i] = 0.01 * static_cast<double>(i) + 1.0 / 3.0;  // not exactly representable
  }
  s.obstacle_pos = {0.5, -0.5, -0.25, 0.75};
  w.set_state(s);

  const dener::State back = w.get_state();
  EXPECT_TRUE(same_bits(back.agent_pos, s.agent_pos));
  EXPECT_TRUE(same_bits(back.agent_vel, s.agent_vel));
  EXPECT_TRUE(same_bits(back.obstacle_pos, s.obstacle_pos));
  for (double r : w.rewards()) EXPECT_EQ(r, 0.0);  // set_state zeroes the rewards
  EXPECT_EQ(w.info().steps, 1);                      // and keeps the step counter

  // The observation follows the injected state: agent 0 sees its own velocity and position.
  const std::vector<double> obs = w.observe();
  EXPECT_EQ(obs[0], s.agent_vel[0]);
  EXPECT_EQ(obs[1], s.agent_vel[1]);
  EXPECT_EQ(obs[2], s.agent_pos[0]);
  EXPECT_EQ(obs[3], s.agent_pos[1]);
}

TEST(CppWorld, EmptySpansSkipOrKeepAPartOfTheState) {
  dener::World w{dener::WorldConfig{}};
  const dener::State before = w.get_state();
  std::vector<double> pos(before.agent_pos.size(), 0.125);
  w.set_state(pos);  // velocities and obstacles kept
  const dener::State after = w.get_state();
  EXPECT_TRUE(same_bits(after.agent_pos, pos));
  EXPECT_TRUE(same_bits(after.agent_vel, before.agent_vel));
  EXPECT_TRUE(same_bits(after.obstacle_pos, before.obstacle_pos));

  // get_state with only the obstacle span writes only that.
  std::vector<double> obstacles(before.obstacle_pos.size(), -1.0);
  w.get_state({}, {}, obstacles);
  EXPECT_TRUE(same_bits(obstacles, before.obstacle_pos));
}

TEST(CppWorld, ResetWithASeedIsReproducible) {
  dener::World w{dener::WorldConfig{}};
  w.reset(42);
  const dener::State first = w.get_state();
  const std::vector<double> first_obs = w.observe();
  const std::vector<double> actions(static_cast<size_t>(w.info().n_agents) * 2, -0.4);
  for (int t = 0; t < 5; ++t) w.step(actions);
  ASSERT_FALSE(same_bits(w.get_state().agent_pos, first.agent_pos));

  w.reset(42);
  EXPECT_TRUE(same_bits(w.get_state().agent_pos, first.agent_pos));
  EXPECT_TRUE(same_bits(w.get_state().obstacle_pos, first.obstacle_pos));
  EXPECT_TRUE(same_bits(w.observe(), first_obs));
  EXPECT_EQ(w.info().steps, 0);

  w.reset(43);
  EXPECT_FALSE(same_bits(w.get_state().agent_pos, first.agent_pos));

  // A world created with seed 42 starts at the same episode: both begin the stream at 42.
  dener::WorldConfig cfg;
  cfg->seed = 42;
  const dener::World fresh(cfg);
  EXPECT_TRUE(same_bits(fresh.get_state().agent_pos, first.agent_pos));

  // The unseeded reset moves on along the stream: a new episode.
  w.reset(42);
  EXPECT_EQ(w.info().episode, 0);  // a seeded reset restarts the stream's episode count
  w.reset();
  EXPECT_EQ(w.info().episode, 1);
  EXPECT_FALSE(same_bits(w.get_state().agent_pos, first.agent_pos));
}

// ---------------------------------------------------------------------------------------------
// Network
// ---------------------------------------------------------------------------------------------

TEST(CppWorld, KnnNeighboursAreCsrWithKPerAgent) {
  dener::WorldConfig cfg;
  cfg->n_pursuers = 6;
  cfg->protocol = DENER_PROTOCOL_KNN;
  cfg->knn_k = 2;
  const dener::World w(cfg);
  const dener::Neighbours n = w.neighbours();
  const auto n_agents = static_cast<size_t>(w.info().n_agents);
  ASSERT_EQ(n.offsets.size(), n_agents + 1);
  ASSERT_EQ(n.indices.size(), n_agents * 2);
  EXPECT_EQ(n.offsets.front(), 0);
  EXPECT_EQ(static_cast<size_t>(n.offsets.back()), n.indices.size());
  for (size_t i = 0; i < n_agents; ++i) {
    const auto ni = n.of(static_cast<int32_t>(i));
    EXPECT_EQ(ni.size(), 2u);
    for (int32_t j : ni) {
      EXPECT_NE(static_cast<size_t>(j), i);
      EXPECT_GE(j, 0);
      EXPECT_LT(static_cast<size_t>(j), n_agents);
    }
  }
  const dener_network_stats st = w.network_stats();
  EXPECT_EQ(st.struct_size, sizeof(dener_network_stats));
  EXPECT_EQ(st.n_edges, static_cast<int64_t>(n.indices.size()));
  EXPECT_DOUBLE_EQ(st.mean_degree, 2.0);
}

TEST(CppWorld, CoverageRangeNeighboursFollowTheInjectedPositions) {
  dener::WorldConfig cfg;
  cfg->n_pursuers = 3;
  cfg->protocol = DENER_PROTOCOL_CR;
  cfg->d_cr = 0.5;
  dener::World w(cfg);
  // Pursuers 0 and 1 within range, pursuer 2 and the evader far away and apart.
  w.set_state(std::vector<double>{0.0, 0.0, 0.3, 0.0, 5.0, 5.0, -5.0, -5.0});
  const dener::Neighbours n = w.neighbours();
  ASSERT_EQ(n.indices.size(), 2u);
  ASSERT_EQ(n.of(0).size(), 1u);
  EXPECT_EQ(n.of(0)[0], 1);
  ASSERT_EQ(n.of(1).size(), 1u);
  EXPECT_EQ(n.of(1)[0], 0);
  EXPECT_TRUE(n.of(2).empty());
  EXPECT_TRUE(n.of(3).empty());
  EXPECT_EQ(w.network_stats().reach_share, 0.0);

  // Nobody in range: the size query returns 0 edges and the second call still succeeds.
  w.set_state(std::vector<double>{0.0, 0.0, 3.0, 0.0, 5.0, 5.0, -5.0, -5.0});
  const dener::Neighbours none = w.neighbours();
  EXPECT_TRUE(none.indices.empty());
  EXPECT_EQ(none.offsets.size(), 5u);
  EXPECT_EQ(none.offsets.back(), 0);
}

TEST(CppWorld, NoProtocolMeansNoEdges) {
  dener::WorldConfig cfg;
  cfg->protocol = DENER_PROTOCOL_NONE;
  const dener::World w(cfg);
  const dener::Neighbours n = w.neighbours();
  EXPECT_TRUE(n.indices.empty());
  EXPECT_EQ(n.offsets, std::vector<int32_t>(5, 0));
  EXPECT_EQ(w.network_stats().n_edges, 0);
}

// ---------------------------------------------------------------------------------------------
// Views of an owned World
// ---------------------------------------------------------------------------------------------

TEST(CppWorldView, AViewOfAWorldActsOnThatWorld) {
  dener::World w{dener::WorldConfig{}};
  dener::WorldView v = w;  // implicit, from an lvalue World
  EXPECT_EQ(v.get(), w.get());
  v.reset();
  EXPECT_EQ(w.info().episode, 1);
  {
    const dener::WorldView copy = v;  // a copy of a view destroys nothing when it goes
    EXPECT_EQ(copy.get(), w.get());
  }
  const std::vector<double> actions(static_cast<size_t>(w.info().n_agents) * 2, 0.2);
  w.step(actions);
  EXPECT_EQ(v.info().steps, 1);

  const dener::WorldView empty;
  EXPECT_FALSE(empty);
  EXPECT_EQ(expect_error([&] { (void)empty.observe(); }).status(), DENER_ERR_NULL_POINTER);
}

// metrics(): the distance of every pursuer to its nearest evader, from the positions.
TEST(CppWorld, MetricsAreThePursuitDistancesOfTheState) {
  dener::World w{dener::WorldConfig{}.set(&dener_world_config::n_pursuers, 4).set(&dener_world_config::n_evaders, 2)};
  const dener_world_info info = w.info();
  const dener::State s = w.get_state();
  double lo = INFINITY, hi = 0.0, sum = 0.0;
  for (size_t p = 0; p < static_cast<size_t>(info.n_pursuers); ++p) {
    double nearest = INFINITY;
    for (size_t e = static_cast<size_t>(info.n_pursuers); e < static_cast<size_t>(info.n_agents); ++e)
      nearest = std::min(nearest, std::hypot(s.agent_pos[2 * e] - s.agent_pos[2 * p],
                                             s.agent_pos[2 * e + 1] - s.agent_pos[2 * p + 1]));
    lo = std::min(lo, nearest);
    hi = std::max(hi, nearest);
    sum += nearest;
  }
  const dener_step_metrics m = w.metrics();
  EXPECT_EQ(m.struct_size, sizeof m);
  EXPECT_NEAR(m.dist_min, lo, 1e-12);
  EXPECT_NEAR(m.dist_mean, sum / info.n_pursuers, 1e-12);
  EXPECT_NEAR(m.dist_max, hi, 1e-12);
  EXPECT_GE(m.captures, 0);
  EXPECT_EQ(expect_error([] { (void)dener::WorldView{}.metrics(); }).status(), DENER_ERR_NULL_POINTER);
}

}  // namespace
