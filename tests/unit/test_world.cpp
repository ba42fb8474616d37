// World behaviour beyond the MPE reference: reset, validation, the grid path at scale, the
// local observation, and bad input that must change nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "dener/core/error.hpp"
#include "dener/core/grid.hpp"
#include "dener/core/rng.hpp"
#include "dener/core/world.hpp"

namespace {

using dener::core::Error;
using dener::core::Errc;
using dener::core::ObsMode;
using dener::core::kMaxAccel;
using dener::core::kMaxContactForce;
using dener::core::kMaxAction;
using dener::core::kMaxDt;
using dener::core::kMaxRewardWeight;
using dener::core::kMaxState;
using dener::core::kMaxSpeed;
using dener::core::kMinContactMargin;
using dener::core::kMinMass;
using dener::core::Rng;
using dener::core::SpatialGrid;
using dener::core::Vec2;
using dener::core::World;
using dener::core::WorldConfig;

std::vector<double> random_actions(Rng& rng, int32_t n_agents) {
  std::vector<double> u(static_cast<size_t>(2 * n_agents));
  for (double& x : u) x = rng.uniform(-1.0, 1.0);
  return u;
}

std::vector<double> observe(const World& w) {
  std::vector<double> obs(static_cast<size_t>(w.n_agents()) * w.obs_stride());
  w.observe(obs.data(), w.obs_stride());
  return obs;
}

TEST(WorldReset, DrawsInsideTheArenaWithZeroVelocity) {
  WorldConfig cfg;
  cfg.n_pursuers = 200;
  cfg.n_obstacles = 100;
  cfg.arena_half_size = 3.0;
  World w(cfg);
  double max_agent = 0.0, max_obstacle = 0.0;
  for (const Vec2& p : w.positions()) max_agent = std::max({max_agent, std::abs(p.x), std::abs(p.y)});
  for (const Vec2& o : w.obstacles()) max_obstacle = std::max({max_obstacle, std::abs(o.x), std::abs(o.y)});
  for (const Vec2& v : w.velocities()) EXPECT_EQ(v.x == 0.0 && v.y == 0.0, true);
  EXPECT_LE(max_agent, 3.0);
  EXPECT_GT(max_agent, 2.7);  // uniform over the whole square, not a corner of it
  EXPECT_LE(max_obstacle, 0.9 * 3.0);
  EXPECT_GT(max_obstacle, 0.8 * 3.0);
  EXPECT_EQ(w.episode(), 0);
  EXPECT_EQ(w.steps(), 0);
}

TEST(WorldReset, SameSeedSameEpisodeDifferentSeedDifferent) {
  WorldConfig cfg;
  cfg.seed = 42;
  World a(cfg), b(cfg);
  EXPECT_EQ(observe(a), observe(b));
  a.reset();
  b.reset();
  EXPECT_EQ(observe(a), observe(b));
  const auto second = observe(a);
  a.reset_seeded(7);
  b.reset_seeded(7);
  EXPECT_EQ(observe(a), observe(b));
  EXPECT_NE(observe(a), second);
  EXPECT_EQ(a.episode(), 0);
}

TEST(WorldValidation, RejectsBadConfigsNamingTheField) {
  auto expect_invalid = [](WorldConfig cfg, const char* field) {
    try {
      World w(cfg);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Errc::invalid_argument);
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  WorldConfig c;
  c.n_pursuers = 0;
  expect_invalid(c, "n_pursuers");
  c = {};
  c.arena_half_size = -1.0;
  expect_invalid(c, "arena_half_size");
  c = {};
  c.pursuer_radius = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(c, "pursuer_radius");
  c = {};
  c.obs_mode = static_cast<ObsMode>(7);
  expect_invalid(c, "obs_mode");
  c = {};
  c.damping = 1.5;
  expect_invalid(c, "damping");
  c = {};
  c.d_cr = 0.0;
  expect_invalid(c, "d_cr");
  c = {};
  c.knn_k = 0;
  expect_invalid(c, "knn_k");
  c = {};
  c.hops = 4;
  expect_invalid(c, "hops");
  c = {};
  c.np_weights[1] = std::numeric_limits<double>::infinity();
  expect_invalid(c, "np_weights[1]");
}

TEST(WorldStep, NonFiniteActionsChangeNothing) {
  World w(WorldConfig{});
  Rng rng(1);
  w.step(random_actions(rng, w.n_agents()).data());
  const auto pos = w.positions();
  const auto vel = w.velocities();
  const auto rewards = w.rewards();
  auto u = random_actions(rng, w.n_agents());
  u[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(w.step(u.data()), Error);
  u[3] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(w.step(u.data()), Error);
  EXPECT_EQ(w.steps(), 1);
  for (int32_t i = 0; i < w.n_agents(); ++i) {
    EXPECT_EQ(w.positions()[i].x, pos[i].x);
    EXPECT_EQ(w.velocities()[i].y, vel[i].y);
  }
  EXPECT_EQ(w.rewards(), rewards);
}

TEST(WorldState, SetStateRejectsNonFiniteAndKeepsTheOldState) {
  World w(WorldConfig{});
  const auto pos = w.positions();
  std::vector<Vec2> bad = pos;
  bad[1].y = std::numeric_limits<double>::infinity();
  EXPECT_THROW(w.set_state(bad.data(), nullptr, nullptr), Error);
  for (size_t i = 0; i < pos.size(); ++i) EXPECT_EQ(w.positions()[i].y, pos[i].y);
}

// Issue 12: dener_world_state_set took positions of +-1e308, whose differences overflow in the
// observations and rewards. An injected state is bounded by kMaxState per axis.
TEST(WorldState, SetStateRefusesValuesBeyondTheStateBound) {
  World w(WorldConfig{});
  const auto pos = w.positions();
  std::vector<Vec2> bad = pos;
  bad[2].x = -1e308;
  try {
    w.set_state(bad.data(), nullptr, nullptr);
    ADD_FAILURE() << "a position of -1e308 was taken";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("agent_pos[4] = -1e+308 is outside [-1e+150, 1e+150]"), std::string::npos)
        << e.what();
  }
  std::vector<Vec2> vel(pos.size()), obstacles(2);
  vel[0].y = 2 * kMaxState;
  EXPECT_THROW(w.set_state(nullptr, vel.data(), nullptr), Error);
  obstacles[1].x = std::nextafter(kMaxState, 1e300);
  EXPECT_THROW(w.set_state(nullptr, nullptr, obstacles.data()), Error);
  for (size_t i = 0; i < pos.size(); ++i) EXPECT_EQ(w.positions()[i].x, pos[i].x);
}

TEST(WorldPhysics, CoincidentBodiesDoNotProduceNaN) {
  WorldConfig cfg;
  World w(cfg);
  std::vector<Vec2> same(static_cast<size_t>(w.n_agents()), Vec2{0.1, 0.2});
  w.set_state(same.data(), nullptr, nullptr);
  std::vector<double> u(static_cast<size_t>(2 * w.n_agents()), 0.0);
  w.step(u.data());
  for (const Vec2& p : w.positions()) EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y));
}

TEST(WorldPhysics, SpeedIsClampedPerRole) {
  WorldConfig cfg;
  World w(cfg);
  std::vector<double> u(static_cast<size_t>(2 * w.n_agents()), 50.0);  // far beyond [-1, 1]
  for (int t = 0; t < 5; ++t) w.step(u.data());
  for (int32_t i = 0; i < w.n_agents(); ++i) {
    const double speed = std::hypot(w.velocities()[i].x, w.velocities()[i].y);
    EXPECT_LE(speed, (w.is_evader(i) ? cfg.evader_max_speed : cfg.pursuer_max_speed) + 1e-12);
  }
}

// Issue 12: finite, in-range values (pursuer_accel = 1e308 with u = 10; mass = 1e-310) made
// positions Inf/NaN while the step succeeded. The physics bounds refuse those configs; at the
// bounds' extremes every step stays finite for |u| up to kMaxAction; a larger action is refused
// with Errc::invalid_argument, naming it, and the world stays as it was.
WorldConfig extreme_physics() {
  WorldConfig cfg;
  cfg.pursuer_accel = cfg.evader_accel = kMaxAccel;
  cfg.pursuer_max_speed = cfg.evader_max_speed = kMaxSpeed;
  cfg.mass = kMinMass;
  cfg.dt = kMaxDt;
  cfg.contact_force = kMaxContactForce;
  cfg.contact_margin = kMinContactMargin;
  return cfg;
}

bool all_finite(const World& w) {
  for (int32_t i = 0; i < w.n_agents(); ++i) {
    const Vec2 p = w.positions()[i], v = w.velocities()[i];
    if (!std::isfinite(p.x + p.y + v.x + v.y) || !std::isfinite(w.rewards()[i])) return false;
  }
  for (double o : observe(w))
    if (!std::isfinite(o)) return false;
  return true;
}

TEST(WorldPhysics, BoundsRefuseOverflowingConfigs) {
  auto expect_invalid = [](WorldConfig cfg, const char* field) {
    try {
      World w(cfg);
      ADD_FAILURE() << "accepted " << field;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Errc::invalid_argument);
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  WorldConfig c;
  c.pursuer_accel = 1e308;
  expect_invalid(c, "pursuer_accel");
  c = {};
  c.mass = 1e-310;
  expect_invalid(c, "mass");
  c = {};
  c.dt = 1e300;
  expect_invalid(c, "dt");
  c = {};
  c.evader_max_speed = 1e200;
  expect_invalid(c, "evader_max_speed");
  c = {};
  c.contact_margin = 1e-320;
  expect_invalid(c, "contact_margin");
  EXPECT_NO_THROW(World{extreme_physics()});
}

TEST(WorldPhysics, StaysFiniteAtTheBoundsWithLargeActions) {
  for (int32_t big : {0, 1}) {  // the all-pairs and the grid paths
    WorldConfig cfg = extreme_physics();
    if (big) cfg.n_pursuers = 80;
    World w(cfg);
    for (double u0 : {10.0, -kMaxAction, kMaxAction}) {
      std::vector<double> u(static_cast<size_t>(2 * w.n_agents()));
      for (size_t k = 0; k < u.size(); ++k) u[k] = (k % 3 == 0 ? -u0 : u0);
      for (int t = 0; t < 5; ++t) ASSERT_NO_THROW(w.step(u.data())) << "u " << u0;
      ASSERT_TRUE(all_finite(w)) << "u " << u0;
      // A huge velocity keeps its direction and is cut to the max speed (not to 0).
      const double speed = std::hypot(w.velocities()[0].x, w.velocities()[0].y);
      EXPECT_NEAR(speed, kMaxSpeed, 1e-6 * kMaxSpeed) << "u " << u0;
    }
  }
}

TEST(WorldPhysics, AnOutOfBoundActionIsRefusedAndChangesNothing) {
  World w(extreme_physics());
  Rng rng(5);
  w.step(random_actions(rng, w.n_agents()).data());
  const auto pos = w.positions(), vel = w.velocities();
  const auto rewards = w.rewards(), obs = observe(w);
  auto u = random_actions(rng, w.n_agents());
  u[5] = 1e300;  // agent 2: u * accel / mass * dt would overflow
  try {
    w.step(u.data());
    ADD_FAILURE() << "an action of 1e300 was taken";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("actions[5] = 1e+300 is outside [-1000000, 1000000]"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(w.steps(), 1);
  for (int32_t i = 0; i < w.n_agents(); ++i) {
    EXPECT_EQ(w.positions()[i].x, pos[i].x);
    EXPECT_EQ(w.positions()[i].y, pos[i].y);
    EXPECT_EQ(w.velocities()[i].x, vel[i].x);
    EXPECT_EQ(w.velocities()[i].y, vel[i].y);
  }
  EXPECT_EQ(w.rewards(), rewards);
  EXPECT_EQ(observe(w), obs);
  u[5] = 0.5;  // the world goes on with sane actions
  EXPECT_NO_THROW(w.step(u.data()));
  EXPECT_TRUE(all_finite(w));
}

// At every bound at once (state, action, physics, reward weights), for each observation mode,
// network, reward form and integration order, on the all-pairs and the grid paths: observations,
// rewards and the next states stay finite.
TEST(WorldPhysics, EverythingStaysFiniteAtAllTheBounds) {
  for (int32_t variant = 0; variant < 16; ++variant) {
    WorldConfig cfg = extreme_physics();
    // mpe2 moves the positions by the injected (unclamped) velocities first.
    cfg.integration = variant & 8 ? dener::core::Integration::mpe2 : dener::core::Integration::openai;
    cfg.obs_mode = variant & 1 ? ObsMode::local : ObsMode::mpe;
    cfg.protocol = variant & 2 ? dener::core::Protocol::cr : dener::core::Protocol::knn;
    cfg.bound_form = variant & 4 ? dener::core::BoundForm::mpe_scaled : dener::core::BoundForm::exp;
    cfg.d_cr = cfg.sensing_range = 1e300;
    cfg.np_weights = {kMaxRewardWeight, -kMaxRewardWeight, kMaxRewardWeight};
    cfg.bound_cap = cfg.w_collision = cfg.w_capture = cfg.w_distance = kMaxRewardWeight;
    if (variant & 4) cfg.n_pursuers = 80;
    World w(cfg);
    std::vector<Vec2> pos(static_cast<size_t>(w.n_agents())), vel(pos.size()), obstacles(2);
    for (size_t i = 0; i < pos.size(); ++i) {
      const double s = i % 2 ? kMaxState : -kMaxState;
      pos[i] = i % 3 ? Vec2{s, -s} : Vec2{0.0, 0.0};
      vel[i] = Vec2{-s, s};
    }
    obstacles[0] = Vec2{kMaxState, kMaxState};
    obstacles[1] = Vec2{-kMaxState, 0.0};
    w.set_state(pos.data(), vel.data(), obstacles.data());
    ASSERT_TRUE(all_finite(w)) << "variant " << variant;
    std::vector<double> u(static_cast<size_t>(2 * w.n_agents()));
    for (size_t k = 0; k < u.size(); ++k) u[k] = k % 3 ? kMaxAction : -kMaxAction;
    for (int t = 0; t < 3; ++t) ASSERT_NO_THROW(w.step(u.data())) << "variant " << variant;
    EXPECT_TRUE(all_finite(w)) << "variant " << variant;
    for (double term : w.terms()) EXPECT_TRUE(std::isfinite(term)) << "variant " << variant;
  }
}

// The grid never converts a non-finite or out-of-range double to int (grid.cpp; UBSan's
// float-cast-overflow): points spread over more than DBL_MAX, or NaN, still index.
TEST(SpatialGridBuild, ExtremeAndNonFinitePointsIndexSafely) {
  const double big = std::numeric_limits<double>::max();
  const std::vector<std::vector<Vec2>> sets = {
      {{-big, -big}, {big, big}, {0.0, 0.0}},
      {{-1e300, 0.0}, {1e300, 1.0}, {0.5, 1e300}},
      {{std::nan(""), 0.0}, {1.0, 1.0}, {2.0, std::nan("")}},
      {{0.0, 0.0}, {std::numeric_limits<double>::infinity(), 1.0}, {1.0, 1.0}},
  };
  for (const auto& pts : sets) {
    SpatialGrid g;
    g.build(pts.data(), static_cast<int32_t>(pts.size()), 0.1);
    std::vector<int32_t> seen;
    g.for_each_candidate(Vec2{0.0, 0.0}, big, [&](int32_t i) { seen.push_back(i); });
    EXPECT_LE(seen.size(), pts.size());
    for (int32_t ring = 0; ring < 3; ++ring) g.for_each_in_ring(Vec2{1.0, 1.0}, ring, [](int32_t) {});
    (void)g.ring_clearance(Vec2{1.0, 1.0}, 1);
  }
}

// A crowded world where many contacts happen: the grid path and the all-pairs path must agree
// for every state, observation and reward over many steps. They add contact forces in another
// order, and contacts amplify rounding, so the tolerance is the reference test's 1e-9.
constexpr double kTol = 1e-9;

class GridMatchesAllPairs : public ::testing::TestWithParam<ObsMode> {};

TEST_P(GridMatchesAllPairs, OverManySteps) {
  WorldConfig cfg;
  cfg.n_pursuers = 150;
  cfg.n_evaders = 3;
  cfg.n_obstacles = 40;
  cfg.arena_half_size = 2.0;  // dense: plenty of overlaps
  cfg.obs_mode = GetParam();
  cfg.sensing_range = 0.6;
  cfg.local_k_agents = 4;
  cfg.seed = 9;
  World grid(cfg), pairs(cfg);
  grid.set_brute_force_limit(0);
  pairs.set_brute_force_limit(1 << 30);
  Rng rng(3);
  for (int t = 0; t < 30; ++t) {
    const auto u = random_actions(rng, cfg.n_agents());
    grid.step(u.data());
    pairs.step(u.data());
    for (int32_t i = 0; i < cfg.n_agents(); ++i) {
      ASSERT_NEAR(grid.positions()[i].x, pairs.positions()[i].x, kTol) << "t " << t << " agent " << i;
      ASSERT_NEAR(grid.positions()[i].y, pairs.positions()[i].y, kTol);
      ASSERT_NEAR(grid.rewards()[i], pairs.rewards()[i], kTol) << "t " << t << " agent " << i;
    }
    const auto og = observe(grid), op = observe(pairs);
    for (size_t k = 0; k < og.size(); ++k) ASSERT_NEAR(og[k], op[k], kTol) << "obs " << k;
  }
  // The dense layout really produced collisions (non-zero collision terms).
  double collisions = 0.0;
  for (int32_t i = 0; i < cfg.n_agents(); ++i) collisions += grid.terms()[static_cast<size_t>(i) * 5 + 1];
  EXPECT_LT(collisions, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Modes, GridMatchesAllPairs, ::testing::Values(ObsMode::mpe, ObsMode::local));

TEST(LocalObservation, SizeIsIndependentOfTheSwarm) {
  WorldConfig small, large;
  small.obs_mode = large.obs_mode = ObsMode::local;
  large.n_pursuers = 500;
  large.n_obstacles = 50;
  EXPECT_EQ(World(small).obs_dim(0), World(large).obs_dim(0));
  EXPECT_EQ(World(small).obs_dim(0), 4 + 3 * small.local_k_obstacles + 3 * small.local_k_agents + 5);
}

TEST(LocalObservation, ListsNearestFirstWithinRangeAndZerosTheRest) {
  WorldConfig cfg;
  cfg.obs_mode = ObsMode::local;
  cfg.n_pursuers = 4;
  cfg.n_evaders = 1;
  cfg.n_obstacles = 2;
  cfg.local_k_obstacles = 3;
  cfg.local_k_agents = 2;
  cfg.sensing_range = 1.0;
  World w(cfg);
  // Pursuer 0 at the origin; teammates at distances 0.5, 0.3, 2.0; evader at 0.8; obstacles at
  // 0.9 and 1.5 (out of range).
  const std::vector<Vec2> pos = {{0, 0}, {0.5, 0}, {0, 0.3}, {2.0, 0}, {0, -0.8}};
  const std::vector<Vec2> vel = {{0.1, 0.2}, {0, 0}, {0, 0}, {0, 0}, {0.7, -0.4}};
  const std::vector<Vec2> obstacles = {{-0.9, 0}, {0, 1.5}};
  w.set_state(pos.data(), vel.data(), obstacles.data());
  std::vector<double> o(static_cast<size_t>(w.obs_dim(0)));
  w.observe_agent(0, o.data());
  const std::vector<double> expected = {
      0.1, 0.2, 0, 0,                 // own velocity, position
      -0.9, 0, 1, 0, 0, 0, 0, 0, 0,   // obstacles: one visible, two empty slots
      0, 0.3, 1, 0.5, 0, 1,           // teammates nearest first; the one at 2.0 is out of range
      0, -0.8, 0.7, -0.4, 1};         // evader: relative position, velocity, visible
  ASSERT_EQ(o.size(), expected.size());
  for (size_t k = 0; k < o.size(); ++k) EXPECT_DOUBLE_EQ(o[k], expected[k]) << "index " << k;

  // The evader's view: its nearest pursuers within range (0 at 0.8, then 1 at 0.943; 2 is 1.1
  // away) and the nearest pursuer as its target.
  w.observe_agent(4, o.data());
  EXPECT_DOUBLE_EQ(o[4 + 9 + 0], 0.0);   // first threat: pursuer 0 at (0, +0.8) relative
  EXPECT_DOUBLE_EQ(o[4 + 9 + 1], 0.8);
  EXPECT_DOUBLE_EQ(o[4 + 9 + 2], 1.0);
  EXPECT_DOUBLE_EQ(o[4 + 9 + 3], 0.5);   // second threat: pursuer 1 at (0.5, 0.8) relative
  EXPECT_DOUBLE_EQ(o[4 + 9 + 4], 0.8);
  EXPECT_DOUBLE_EQ(o[4 + 9 + 5], 1.0);
  EXPECT_DOUBLE_EQ(o[4 + 9 + 6 + 0], 0.0);  // target: pursuer 0, with its velocity
  EXPECT_DOUBLE_EQ(o[4 + 9 + 6 + 1], 0.8);
  EXPECT_DOUBLE_EQ(o[4 + 9 + 6 + 2], 0.1);
  EXPECT_DOUBLE_EQ(o[4 + 9 + 6 + 4], 1.0);
}


// The local observation by the definition, slowly: sort every candidate list by (d2, index).
std::vector<double> local_obs_by_sorting(const World& w, int32_t a) {
  const WorldConfig& c = w.config();
  const auto& pos = w.positions();
  const auto& vel = w.velocities();
  const auto& obs = w.obstacles();
  const Vec2 p = pos[static_cast<size_t>(a)];
  const double s2 = c.sensing_range * c.sensing_range;
  auto d2 = [&](Vec2 q) { return (p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y); };
  using Cand = std::pair<double, int32_t>;
  auto rows = [&](std::vector<Cand> cand, int32_t k, const std::vector<Vec2>& pts, std::vector<double>& out) {
    std::sort(cand.begin(), cand.end());
    for (int32_t r = 0; r < k; ++r) {
      if (r < static_cast<int32_t>(cand.size())) {
        const Vec2 q = pts[static_cast<size_t>(cand[static_cast<size_t>(r)].second)];
        out.insert(out.end(), {q.x - p.x, q.y - p.y, 1.0});
      } else {
        out.insert(out.end(), {0.0, 0.0, 0.0});
      }
    }
  };
  std::vector<double> out = {vel[static_cast<size_t>(a)].x, vel[static_cast<size_t>(a)].y, p.x, p.y};
  std::vector<Cand> co, cp, ct;
  for (int32_t o = 0; o < c.n_obstacles; ++o)
    if (d2(obs[static_cast<size_t>(o)]) <= s2) co.emplace_back(d2(obs[static_cast<size_t>(o)]), o);
  const bool a_evader = a >= c.n_pursuers;
  for (int32_t j = 0; j < c.n_agents(); ++j) {
    const double d = d2(pos[static_cast<size_t>(j)]);
    if (j == a || d > s2) continue;
    const bool j_evader = j >= c.n_pursuers;
    if (!j_evader) cp.emplace_back(d, j);
    if (j_evader != a_evader) ct.emplace_back(d, j);
  }
  rows(co, c.local_k_obstacles, obs, out);
  rows(cp, c.local_k_agents, pos, out);
  std::sort(ct.begin(), ct.end());
  if (ct.empty()) {
    out.insert(out.end(), {0.0, 0.0, 0.0, 0.0, 0.0});
  } else {
    const auto t = static_cast<size_t>(ct[0].second);
    out.insert(out.end(), {pos[t].x - p.x, pos[t].y - p.y, vel[t].x, vel[t].y, 1.0});
  }
  return out;
}

// Small worlds take a vectorised all-pairs path (four agents at a time, fixed insertion
// networks for k <= 4, insertion lists above). Against the definition, for every k of the
// fixed and the general code, on random worlds and on a lattice full of exact distance ties,
// through both observe() and observe_agent().
TEST(LocalObservation, SmallWorldPathMatchesTheDefinition) {
  for (int32_t k : {0, 1, 2, 3, 4, 5, 9}) {
    for (int32_t n_pursuers : {1, 3, 10, 13}) {
      for (bool lattice : {false, true}) {
        WorldConfig cfg;
        cfg.obs_mode = ObsMode::local;
        cfg.n_pursuers = n_pursuers;
        cfg.n_evaders = 2;
        cfg.n_obstacles = 5;
        cfg.local_k_agents = k;
        cfg.local_k_obstacles = std::min(k, 6);
        cfg.sensing_range = 0.9;
        cfg.seed = static_cast<uint64_t>(100 * k + n_pursuers);
        World w(cfg);
        if (lattice) {  // every body on a 0.25 m lattice: many equal distances
          std::vector<Vec2> pos, vel(static_cast<size_t>(cfg.n_agents())), obs;
          for (int32_t i = 0; i < cfg.n_agents(); ++i) pos.push_back({0.25 * (i % 4) - 0.5, 0.25 * (i / 4) - 0.5});
          for (int32_t o = 0; o < cfg.n_obstacles; ++o) obs.push_back({0.25 * (o % 3), -0.25 * (o / 3)});
          w.set_state(pos.data(), vel.data(), obs.data());
        }
        const auto all = observe(w);
        std::vector<double> one(static_cast<size_t>(w.obs_stride()));
        for (int32_t a = 0; a < cfg.n_agents(); ++a) {
          const auto want = local_obs_by_sorting(w, a);
          ASSERT_EQ(static_cast<int32_t>(want.size()), w.obs_dim(a));
          w.observe_agent(a, one.data());
          for (size_t i = 0; i < want.size(); ++i) {
            ASSERT_EQ(all[static_cast<size_t>(a) * w.obs_stride() + i], want[i])
                << "k " << k << " pursuers " << n_pursuers << " lattice " << lattice << " agent " << a << " slot " << i;
            ASSERT_EQ(one[i], want[i]) << "observe_agent, agent " << a << " slot " << i;
          }
        }
      }
    }
  }
}

}  // namespace
