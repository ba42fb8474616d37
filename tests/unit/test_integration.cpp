// The two integration orders (WorldConfig::integration): openai (velocity, then position: the
// default, which the MPE reference vectors of test_world_reference.cpp check) and mpe2 (position
// with the old velocity first, as MPE2's and PettingZoo 1.25 mpe's integrate_state). One step
// against numbers worked out by hand, several steps against a re-implementation here of MPE2's
// core.py step (/work/shared/thirdparty/mpe2/_mpe_utils/core.py: apply_action_force,
// apply_environment_force, integrate_state), and the deployment's prediction, which must follow
// the same config.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "dener/core/deploy.hpp"
#include "dener/core/rng.hpp"
#include "dener/core/world.hpp"

namespace {

using dener::core::Integration;
using dener::core::Rng;
using dener::core::Vec2;
using dener::core::World;
using dener::core::WorldConfig;

// One pursuer and one evader far from it, no obstacles: no contact force acts.
WorldConfig lone_pursuer(Integration order) {
  WorldConfig c;
  c.n_pursuers = 1;
  c.n_evaders = 1;
  c.n_obstacles = 0;
  c.integration = order;
  return c;
}

struct Motion {
  Vec2 pos, vel;
};

// The pursuer's state after one step from (pos, vel) under u (the evader rests at (5, 5)).
Motion one_step(Integration order, Vec2 pos, Vec2 vel, Vec2 u) {
  World w(lone_pursuer(order));
  const Vec2 p[2] = {pos, {5.0, 5.0}};
  const Vec2 v[2] = {vel, {0.0, 0.0}};
  w.set_state(p, v, nullptr);
  const double act[4] = {u.x, u.y, 0.0, 0.0};
  w.step(act);
  EXPECT_EQ(w.positions()[1].x, 5.0);  // the evader did not move: no force reached it
  EXPECT_EQ(w.positions()[1].y, 5.0);
  return {w.positions()[0], w.velocities()[0]};
}

// dt 0.1, damping 0.25, mass 1, pursuer accel 3 and max speed 1 (the defaults).
TEST(Integration, DefaultIsOpenai) { EXPECT_EQ(WorldConfig{}.integration, Integration::openai); }

TEST(Integration, Mpe2MovesThePositionWithTheOldVelocityFirst) {
  // v' = 0.75 (0.5, 0.3) + 3 (0.4, -0.7) 0.1 = (0.495, 0.015), |v'| < 1: no clamp.
  const Motion m = one_step(Integration::mpe2, {0.1, -0.2}, {0.5, 0.3}, {0.4, -0.7});
  EXPECT_NEAR(m.pos.x, 0.15, 1e-15);  // 0.1 + 0.5 * 0.1 (the old velocity)
  EXPECT_NEAR(m.pos.y, -0.17, 1e-15);  // -0.2 + 0.3 * 0.1
  EXPECT_NEAR(m.vel.x, 0.495, 1e-15);
  EXPECT_NEAR(m.vel.y, 0.015, 1e-15);
}

TEST(Integration, OpenaiMovesThePositionWithTheNewVelocity) {
  const Motion m = one_step(Integration::openai, {0.1, -0.2}, {0.5, 0.3}, {0.4, -0.7});
  EXPECT_NEAR(m.pos.x, 0.1495, 1e-15);  // 0.1 + 0.495 * 0.1 (the new velocity)
  EXPECT_NEAR(m.pos.y, -0.1985, 1e-15);  // -0.2 + 0.015 * 0.1
  EXPECT_NEAR(m.vel.x, 0.495, 1e-15);
  EXPECT_NEAR(m.vel.y, 0.015, 1e-15);
}

TEST(Integration, Mpe2UsesTheVelocityBeforeTheSpeedCap) {
  // From (2, 0) (above the max speed 1, as set_state allows) with u = (1, 0):
  // v' = 0.75 * 2 + 0.3 = 1.8, clamped to 1.
  const Motion mpe2 = one_step(Integration::mpe2, {0.0, 0.0}, {2.0, 0.0}, {1.0, 0.0});
  EXPECT_NEAR(mpe2.pos.x, 0.2, 1e-15);  // 2 * 0.1: the unclamped old velocity
  EXPECT_NEAR(mpe2.vel.x, 1.0, 1e-15);
  const Motion openai = one_step(Integration::openai, {0.0, 0.0}, {2.0, 0.0}, {1.0, 0.0});
  EXPECT_NEAR(openai.pos.x, 0.1, 1e-15);  // 1 * 0.1: the clamped new velocity
  EXPECT_NEAR(openai.vel.x, 1.0, 1e-15);
  EXPECT_EQ(mpe2.pos.y, 0.0);
  EXPECT_EQ(mpe2.vel.y, 0.0);
}

// ---------------------------------------------------------------------------------------------
// MPE2's World.step, transliterated (numpy's arithmetic on 2-vectors, element by element):
// entities are the agents then the landmarks; p_force[i] = u_i (simple_tag's _set_action has
// already multiplied u by the agent's accel); every pair a < b of colliding entities adds
// get_collision_force; then integrate_state.

struct Mpe2Entity {
  Vec2 pos, vel;
  double size, max_speed;
  bool movable;
};

double logaddexp0(double x) {  // numpy.logaddexp(0, x)
  return x > 0 ? x + std::log1p(std::exp(-x)) : std::log1p(std::exp(x));
}

void mpe2_step(std::vector<Mpe2Entity>& e, const std::vector<Vec2>& action_force, const WorldConfig& c) {
  const size_t n = e.size();
  std::vector<Vec2> f(n, Vec2{0.0, 0.0});
  std::vector<bool> has(n, false);
  for (size_t i = 0; i < action_force.size(); ++i) {  // apply_action_force (no u_noise)
    f[i] = action_force[i];
    has[i] = true;
  }
  for (size_t a = 0; a < n; ++a) {  // apply_environment_force
    for (size_t b = a + 1; b < n; ++b) {
      const double dx = e[a].pos.x - e[b].pos.x, dy = e[a].pos.y - e[b].pos.y;
      const double dist = std::sqrt(dx * dx + dy * dy);
      const double dist_min = e[a].size + e[b].size;
      const double k = c.contact_margin;
      const double penetration = logaddexp0(-(dist - dist_min) / k) * k;
      const double fx = c.contact_force * dx / dist * penetration;
      const double fy = c.contact_force * dy / dist * penetration;
      if (e[a].movable) {
        f[a] = Vec2{fx + f[a].x, fy + f[a].y};
        has[a] = true;
      }
      if (e[b].movable) {
        f[b] = Vec2{-fx + f[b].x, -fy + f[b].y};
        has[b] = true;
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {  // integrate_state
    Mpe2Entity& s = e[i];
    if (!s.movable) continue;
    s.pos = Vec2{s.pos.x + s.vel.x * c.dt, s.pos.y + s.vel.y * c.dt};
    s.vel = Vec2{s.vel.x * (1 - c.damping), s.vel.y * (1 - c.damping)};
    if (has[i]) s.vel = Vec2{s.vel.x + (f[i].x / c.mass) * c.dt, s.vel.y + (f[i].y / c.mass) * c.dt};
    const double speed = std::sqrt(s.vel.x * s.vel.x + s.vel.y * s.vel.y);
    if (speed > s.max_speed) s.vel = Vec2{s.vel.x / speed * s.max_speed, s.vel.y / speed * s.max_speed};
  }
}

std::vector<Mpe2Entity> mpe2_entities(const World& w) {
  const WorldConfig& c = w.config();
  std::vector<Mpe2Entity> e;
  for (int32_t i = 0; i < w.n_agents(); ++i) {
    const bool ev = w.is_evader(i);
    e.push_back({w.positions()[i], w.velocities()[i], ev ? c.evader_radius : c.pursuer_radius,
                 ev ? c.evader_max_speed : c.pursuer_max_speed, true});
  }
  for (const Vec2& o : w.obstacles()) e.push_back({o, Vec2{0.0, 0.0}, c.obstacle_radius, 0.0, false});
  return e;
}

// Do any two bodies overlap (a contact force well above rounding acts)?
bool touching(const std::vector<Mpe2Entity>& e) {
  for (size_t a = 0; a < e.size(); ++a)
    for (size_t b = a + 1; b < e.size(); ++b)
      if (std::hypot(e[a].pos.x - e[b].pos.x, e[a].pos.y - e[b].pos.y) < e[a].size + e[b].size) return true;
  return false;
}

// simple_tag's 3 + 1 + 2 in a small arena, so that bodies touch (contact forces act) over 25
// steps of random actions; and 10 + 1 + 3.
TEST(Integration, Mpe2FollowsMpe2sStepOverAnEpisode) {
  for (const int32_t pursuers : {3, 10}) {
    SCOPED_TRACE("pursuers " + std::to_string(pursuers));
    WorldConfig c;
    c.n_pursuers = pursuers;
    c.n_obstacles = pursuers == 3 ? 2 : 3;
    c.arena_half_size = 0.5;
    c.seed = 11;
    c.integration = Integration::mpe2;
    World w(c);
    std::vector<Mpe2Entity> ref = mpe2_entities(w);
    World openai([&] {
      WorldConfig o = c;
      o.integration = Integration::openai;
      return o;
    }());
    Rng rng(3);
    std::vector<double> u(static_cast<size_t>(2 * w.n_agents()));
    int contact_steps = 0;
    double differs = 0;
    for (int t = 0; t < 25; ++t) {
      for (double& x : u) x = rng.uniform(-1.0, 1.0);
      std::vector<Vec2> force;
      for (int32_t i = 0; i < w.n_agents(); ++i) {
        const double accel = w.is_evader(i) ? c.evader_accel : c.pursuer_accel;
        force.push_back(Vec2{u[2 * i] * accel, u[2 * i + 1] * accel});
      }
      if (touching(ref)) ++contact_steps;
      mpe2_step(ref, force, c);
      w.step(u.data());
      openai.step(u.data());
      for (int32_t i = 0; i < w.n_agents(); ++i) {
        SCOPED_TRACE("step " + std::to_string(t) + " agent " + std::to_string(i));
        EXPECT_NEAR(w.positions()[i].x, ref[i].pos.x, 1e-9);
        EXPECT_NEAR(w.positions()[i].y, ref[i].pos.y, 1e-9);
        EXPECT_NEAR(w.velocities()[i].x, ref[i].vel.x, 1e-9);
        EXPECT_NEAR(w.velocities()[i].y, ref[i].vel.y, 1e-9);
        differs = std::max(differs, std::abs(openai.positions()[i].x - w.positions()[i].x));
      }
    }
    for (int32_t o = 0; o < c.n_obstacles; ++o) {
      EXPECT_EQ(w.obstacles()[o].x, ref[static_cast<size_t>(w.n_agents() + o)].pos.x);
      EXPECT_EQ(w.obstacles()[o].y, ref[static_cast<size_t>(w.n_agents() + o)].pos.y);
    }
    EXPECT_GT(contact_steps, 0) << "no contact: the test does not cover the contact forces";
    EXPECT_GT(differs, 1e-3) << "the two orders gave the same trajectory: the test is blind";
  }
}

// The deployment's prediction runs World::integrate_agent under the policy's world config, so
// it follows the config's order too (no contact forces).
TEST(Integration, DeployPredictionFollowsTheConfig) {
  for (const Integration order : {Integration::openai, Integration::mpe2}) {
    SCOPED_TRACE(order == Integration::mpe2 ? "mpe2" : "openai");
    const WorldConfig c = lone_pursuer(order);
    World w(c);
    const Vec2 p[2] = {{0.1, -0.2}, {5.0, 5.0}};
    const Vec2 v[2] = {{0.5, 0.3}, {0.0, 0.0}};
    w.set_state(p, v, nullptr);
    const double u[4] = {0.4, -0.7, 0.0, 0.0};
    for (int s = 0; s < 3; ++s) w.step(u);
    const Vec2 predicted = dener::core::predict_position(c, false, p[0], v[0], u, 3);
    // The same function; only the compiler's contraction into FMAs (-march=native) may differ
    // between the two call sites, by an ulp.
    EXPECT_NEAR(predicted.x, w.positions()[0].x, 1e-15);
    EXPECT_NEAR(predicted.y, w.positions()[0].y, 1e-15);
  }
  // The orders' predictions are far apart (0.1 (v' - v) per step: 5e-4 here).
  const WorldConfig o = lone_pursuer(Integration::openai), m = lone_pursuer(Integration::mpe2);
  const double u[2] = {0.4, -0.7};
  EXPECT_GT(std::abs(dener::core::predict_position(o, false, {0.1, -0.2}, {0.5, 0.3}, u, 1).x -
                     dener::core::predict_position(m, false, {0.1, -0.2}, {0.5, 0.3}, u, 1).x),
            1e-4);
}

}  // namespace
