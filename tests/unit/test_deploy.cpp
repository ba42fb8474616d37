// The deployment controller (core/deploy.hpp): a chase setpoint is where a World step would put
// the pursuer (checked against World::step itself); a pursuer's setpoint depends only on its own
// local observation; and every safety rule: geofence, max step, stale pose -> HOLD -> LAND ->
// LANDED, rejected poses change nothing, emergency stop, takeoff/land ramps, config and tick
// argument checks. (tick's freedom from allocation is measured through the C ABI in
// tests/capi/test_deploy_c.c, which owns a malloc counter; this binary's counter lives in
// test_checkpoint.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "dener/core/deploy.hpp"
#include "dener/core/error.hpp"
#include "dener/core/learn/checkpoint.hpp"
#include "dener/core/learn/policy.hpp"
#include "dener/core/learn/safetensors.hpp"
#include "dener/core/learn/trainer.hpp"
#include "dener/core/world.hpp"
#include "temp_dir.hpp"

namespace {

using dener::core::DeployConfig;
using dener::core::DeployMode;
using dener::core::Deployment;
using dener::core::DeploySetpoint;
using dener::core::DronePose;
using dener::core::Errc;
using dener::core::Error;
using dener::core::ObsMode;
using dener::core::Vec2;
using dener::core::World;
using dener::core::WorldConfig;
using dener::core::learn::Policy;
using dener::core::learn::Trainer;
using dener::core::learn::TrainerConfig;

// 3 pursuers, 1 evader, 2 obstacles, local observation: sensing range 0.6, the nearest
// teammate and the nearest obstacle only.
WorldConfig local_world() {
  WorldConfig w;
  w.obs_mode = ObsMode::local;
  w.sensing_range = 0.6;
  w.local_k_agents = 1;
  w.local_k_obstacles = 1;
  return w;
}

// An exported, briefly trained policy (a few update rounds, so the biases are not zero).
class DeployTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new dener::test::TempDir();
    TrainerConfig c;
    c.hidden = 16;
    c.batch_size = 32;
    c.learning_starts = 64;
    c.update_every = 25;
    c.replay_capacity = 500;
    c.n_worlds = 1;
    c.n_threads = 1;
    c.share_pursuers = false;
    c.seed = 7;
    Trainer t(local_world(), c);
    t.train(6, nullptr);
    ASSERT_GT(t.update_rounds(), 0);
    dener::core::learn::export_policy(t, dir_->file("p.safetensors"));
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static Policy load() { return Policy::load(dir_->file("p.safetensors")); }

  static DeployConfig cfg() {
    DeployConfig c = dener::core::default_deploy_config(1.0);
    c.fence_min = {-3.0, -3.0, 0.0};
    c.fence_max = {3.0, 3.0, 1.5};
    c.max_step = 10.0;         // no step limit unless a test sets one
    c.max_pose_speed = 1000.0;  // no speed limit on poses unless a test sets one
    return c;
  }

  // Poses of every drone at time t, all at height z (the default altitude: flying).
  static void feed(Deployment& d, double t, const std::vector<Vec2>& xy, double z = 0.5) {
    for (size_t i = 0; i < xy.size(); ++i) d.set_pose(static_cast<int32_t>(i), DronePose{t, xy[i].x, xy[i].y, z, 0.0});
  }

  // Takes off and climbs to the altitude with poses at x, y that follow the setpoints' z (drones
  // that do what they are told); returns the time after the climb.
  static double fly_up(Deployment& d, const std::vector<Vec2>& xy, double t = 0.0) {
    std::vector<DeploySetpoint> sp(static_cast<size_t>(d.n_pursuers()));
    d.takeoff();
    double z = 0.0;
    for (int k = 0; k < 200; ++k, t += 0.05) {
      feed(d, t, xy, z);
      d.tick(t, sp.data(), sp.size());
      z = sp[0].z;
      bool all = true;
      for (int32_t i = 0; i < d.n_pursuers(); ++i) all = all && d.mode(i) == DeployMode::chase;
      if (all) return t + 0.05;
    }
    ADD_FAILURE() << "pursuers never reached CHASE";
    return t;
  }

  static inline dener::test::TempDir* dir_ = nullptr;
};

const std::vector<Vec2> kSpread = {{-0.8, -0.8}, {0.8, -0.8}, {-0.8, 0.8}, {0.8, 0.8}};

void expect_in_fence(const DeploySetpoint& s, const DeployConfig& c) {
  EXPECT_GE(s.x, c.fence_min[0]);
  EXPECT_LE(s.x, c.fence_max[0]);
  EXPECT_GE(s.y, c.fence_min[1]);
  EXPECT_LE(s.y, c.fence_max[1]);
  EXPECT_GE(s.z, c.fence_min[2]);
  EXPECT_LE(s.z, c.fence_max[2]);
}

// ---------------------------------------------------------------------------------------------
// The mapping: the setpoint is where World::step puts the pursuer.

TEST_F(DeployTest, ChaseSetpointIsWhereAWorldStepPutsThePursuer) {
  for (int32_t horizon : {1, 3}) {
    SCOPED_TRACE("horizon " + std::to_string(horizon));
    Policy policy = load();
    Policy reference = load();  // a second copy: the expected action does not come through the controller
    DeployConfig c = cfg();
    c.world_scale = 2.0;  // metres per world unit
    c.horizon_steps = horizon;
    Deployment d(policy, c);
    // Metres; far enough apart that no contact force acts in the reference World.
    // Pursuer 0 sees the evader and obstacle 1 (within 0.6 world units = 1.2 m).
    std::vector<Vec2> xy = {{-1.6, -1.6}, {1.6, -1.6}, {-1.6, 1.6}, {-1.0, -1.2}};
    const double obstacles[4] = {1.6, 1.6, -1.0, -2.2};
    d.set_obstacles(obstacles, 4);
    double t = fly_up(d, xy);

    // Two poses 0.05 s apart: pursuer 0 moving at (0.4, -0.2) m/s, the evader at (-0.6, 0.2).
    feed(d, t, xy);
    std::vector<Vec2> xy2 = xy;
    xy2[0] = Vec2{xy[0].x + 0.4 * 0.05, xy[0].y - 0.2 * 0.05};
    xy2[3] = Vec2{xy[3].x - 0.6 * 0.05, xy[3].y + 0.2 * 0.05};
    feed(d, t + 0.05, xy2);
    std::vector<DeploySetpoint> sp(3);
    d.tick(t + 0.05, sp.data(), sp.size());
    ASSERT_EQ(sp[0].mode, DeployMode::chase);

    // The reference: the policy's world in world units, velocities from the two poses.
    World w(reference.world_config());
    std::vector<Vec2> pos(4), vel(4, Vec2{});
    for (size_t i = 0; i < 4; ++i) pos[i] = Vec2{xy2[i].x / 2.0, xy2[i].y / 2.0};
    vel[0] = Vec2{(xy2[0].x - xy[0].x) / 0.05 / 2.0, (xy2[0].y - xy[0].y) / 0.05 / 2.0};
    vel[3] = Vec2{(xy2[3].x - xy[3].x) / 0.05 / 2.0, (xy2[3].y - xy[3].y) / 0.05 / 2.0};
    const Vec2 obs_w[2] = {{0.8, 0.8}, {-0.5, -1.1}};
    w.set_state(pos.data(), vel.data(), obs_w);
    std::vector<double> obs(static_cast<size_t>(w.obs_dim(0)));
    w.observe_agent(0, obs.data());
    double u0[2];
    reference.act(0, obs.data(), u0);
    ASSERT_TRUE(std::abs(u0[0]) > 1e-6 || std::abs(u0[1]) > 1e-6) << "the actor gives u = 0: the test is blind";
    std::vector<double> u(8, 0.0);
    u[0] = u0[0];
    u[1] = u0[1];
    World still(reference.world_config());  // the same without pursuer 0's velocity
    std::vector<Vec2> vel_still = vel;
    vel_still[0] = Vec2{};
    still.set_state(pos.data(), vel_still.data(), obs_w);
    for (int s = 0; s < horizon; ++s) {
      w.step(u.data());
      still.step(u.data());
    }
    const Vec2 expect = w.positions()[0];
    EXPECT_NEAR(sp[0].x, expect.x * 2.0, 1e-12);
    EXPECT_NEAR(sp[0].y, expect.y * 2.0, 1e-12);
    EXPECT_DOUBLE_EQ(sp[0].z, c.altitude);
    // The measured velocity mattered (the finite difference reached the prediction).
    EXPECT_GT(std::abs(sp[0].x - still.positions()[0].x * 2.0), 1e-3);
  }
}

// ---------------------------------------------------------------------------------------------
// Locality: a pursuer's setpoint depends on its own local observation only.

TEST_F(DeployTest, SetpointDependsOnlyOnTheLocalObservation) {
  Policy policy = load();
  DeployConfig c = cfg();
  // Pursuer 0 at the origin; pursuer 1 its nearest teammate (0.2 away); pursuer 2 within the
  // sensing range (0.5) but not among the k = 1 nearest; the evader within range.
  const std::vector<Vec2> base = {{0.0, 0.0}, {0.2, 0.0}, {0.0, 0.5}, {-0.3, -0.3}};
  auto setpoint0 = [&](const std::vector<Vec2>& last) {
    Deployment d(policy, c);
    double t = fly_up(d, base);
    feed(d, t, last);
    std::vector<DeploySetpoint> sp(3);
    d.tick(t, sp.data(), sp.size());
    EXPECT_EQ(sp[0].mode, DeployMode::chase);
    return sp[0];
  };
  const DeploySetpoint ref = setpoint0(base);

  std::vector<Vec2> far = base;
  far[2] = Vec2{2.5, 2.5};  // out of range
  const DeploySetpoint a = setpoint0(far);
  EXPECT_EQ(a.x, ref.x);
  EXPECT_EQ(a.y, ref.y);

  std::vector<Vec2> second = base;
  second[2] = Vec2{-0.45, 0.1};  // moved within range, still not the nearest teammate
  const DeploySetpoint b = setpoint0(second);
  EXPECT_EQ(b.x, ref.x);
  EXPECT_EQ(b.y, ref.y);

  // The control: moving the nearest teammate, or the evader, does change the setpoint.
  std::vector<Vec2> near = base;
  near[1] = Vec2{0.1, 0.15};
  const DeploySetpoint n = setpoint0(near);
  EXPECT_TRUE(n.x != ref.x || n.y != ref.y) << "the nearest teammate does not matter: the test is blind";
  std::vector<Vec2> ev = base;
  ev[3] = Vec2{0.3, -0.2};
  const DeploySetpoint e = setpoint0(ev);
  EXPECT_TRUE(e.x != ref.x || e.y != ref.y) << "the evader does not matter: the test is blind";
}

// ---------------------------------------------------------------------------------------------
// Geofence and step limit.

TEST_F(DeployTest, EverySetpointStaysInTheFenceAndMovesAtMostMaxStep) {
  // A small max_step (both clamps at work) and a large one (the fence alone).
  for (double max_step : {0.03, 10.0}) {
  SCOPED_TRACE("max_step " + std::to_string(max_step));
  Policy policy = load();
  DeployConfig c = cfg();
  c.fence_min = {-0.5, -0.4, 0.0};
  c.fence_max = {0.5, 0.3, 1.0};
  c.max_step = max_step;
  c.altitude = 0.4;
  c.stale_hold_s = 10.0;
  c.stale_land_s = 20.0;
  c.max_tracking_error = 1e9;  // the poses wander off the setpoints on purpose
  Deployment d(policy, c);
  const std::vector<Vec2> start = {{-0.4, -0.3}, {0.4, -0.3}, {-0.4, 0.2}, {0.4, 0.2}};
  d.takeoff();
  std::vector<DeploySetpoint> sp(3), prev(3);
  bool have_prev = false;
  int at_fence = 0, step_limited = 0;
  double t = 0.0;
  for (int k = 0; k < 400; ++k, t += 0.05) {
    // Poses wander everywhere inside the fence plus the margin, fast: the policy and the
    // velocities would carry the setpoints outside.
    std::vector<Vec2> xy(4);
    for (size_t i = 0; i < 4; ++i)
      xy[i] = Vec2{1.2 * std::sin(0.37 * k + 1.3 * static_cast<double>(i)),
                   1.1 * std::cos(0.29 * k + 0.7 * static_cast<double>(i))};
    feed(d, t, xy, 0.15);  // above landed_z: the drones count as airborne
    d.tick(t, sp.data(), sp.size());
    for (size_t i = 0; i < 3; ++i) {
      SCOPED_TRACE("tick " + std::to_string(k) + " pursuer " + std::to_string(i));
      expect_in_fence(sp[i], c);
      if (sp[i].x == c.fence_min[0] || sp[i].x == c.fence_max[0] || sp[i].y == c.fence_min[1] ||
          sp[i].y == c.fence_max[1])
        ++at_fence;
      if (have_prev) {
        const double dx = sp[i].x - prev[i].x, dy = sp[i].y - prev[i].y, dz = sp[i].z - prev[i].z;
        const double step = std::sqrt(dx * dx + dy * dy + dz * dz);
        EXPECT_LE(step, c.max_step * (1 + 1e-12));
        if (step > c.max_step * (1 - 1e-9)) ++step_limited;
        EXPECT_NEAR(sp[i].vx, dx * c.rate_hz, 1e-9);
        EXPECT_NEAR(sp[i].vy, dy * c.rate_hz, 1e-9);
      }
    }
    prev = sp;
    have_prev = true;
  }
  EXPECT_EQ(d.mode(0), DeployMode::chase);
  // Both clamps were active, or the test proves nothing.
  EXPECT_GT(at_fence, 20);
  if (max_step < 1.0) {
    EXPECT_GT(step_limited, 20);
  }
  }
}

TEST_F(DeployTest, ChaseStepIsCutToMaxStepTowardsThePrediction) {
  Policy policy = load();
  DeployConfig c = cfg();
  c.max_step = 0.004;
  Deployment d(policy, c);
  double t = fly_up(d, kSpread);
  std::vector<DeploySetpoint> before(3), sp(3);
  feed(d, t, kSpread);
  d.tick(t, before.data(), 3);
  // Pursuer 0 suddenly 0.5 m away from where it was: the prediction is far from the setpoint.
  std::vector<Vec2> moved = kSpread;
  moved[0] = Vec2{-0.3, -0.8};
  feed(d, t + 0.05, moved);
  d.tick(t + 0.05, sp.data(), 3);
  const double dx = sp[0].x - before[0].x, dy = sp[0].y - before[0].y, dz = sp[0].z - before[0].z;
  EXPECT_NEAR(std::sqrt(dx * dx + dy * dy + dz * dz), 0.004, 1e-12);
  EXPECT_GT(dx, 0.0039);  // towards the new pose (+x), the whole step along it almost
}

// ---------------------------------------------------------------------------------------------
// Stale poses.

// A lost pose: HOLD, then LAND, and LAND it stays while the pose is lost, the ramp long done
// (never LANDED on the setpoints' word); when the pose returns on the ground, LANDED, and it
// does not take off by itself: only a takeoff call while its pose is fresh re-arms it.
TEST_F(DeployTest, StalePoseHoldsThenLandsThenStaysLanded) {
  Policy policy = load();
  DeployConfig c = cfg();
  c.stale_hold_s = 0.3;
  c.stale_land_s = 1.0;
  c.land_speed = 0.2;
  c.rate_hz = 20.0;
  Deployment d(policy, c);
  double t = fly_up(d, kSpread);
  std::vector<DeploySetpoint> sp(3);
  feed(d, t, kSpread);
  d.tick(t, sp.data(), 3);
  const double last_pose_t = t;
  const DeploySetpoint last = sp[0];
  ASSERT_EQ(last.mode, DeployMode::chase);

  // From now on only pursuer 0's pose stops; the others keep chasing.
  std::vector<DeployMode> seen;
  double prev_z = last.z;
  for (int k = 1; k < 200; ++k) {
    const double now = last_pose_t + 0.05 * k;
    for (int32_t i = 1; i < 4; ++i)
      d.set_pose(i, DronePose{now, kSpread[static_cast<size_t>(i)].x, kSpread[static_cast<size_t>(i)].y, 0.5, 0.0});
    d.tick(now, sp.data(), 3);
    const double age = now - last_pose_t;
    EXPECT_EQ(sp[1].mode, DeployMode::chase);
    EXPECT_EQ(sp[2].mode, DeployMode::chase);
    if (std::abs(age - 0.3) < 1e-9 || std::abs(age - 1.0) < 1e-9) {
      // exactly at a threshold: either side is right
    } else if (age <= 0.3) {
      EXPECT_EQ(sp[0].mode, DeployMode::chase) << "age " << age;
    } else if (age < 1.0) {
      EXPECT_EQ(sp[0].mode, DeployMode::hold) << "age " << age;
    } else {
      EXPECT_EQ(sp[0].mode, DeployMode::land) << "age " << age;
    }
    if (sp[0].mode != DeployMode::chase) {
      // Hold and land keep the last commanded x, y.
      EXPECT_EQ(sp[0].x, last.x);
      EXPECT_EQ(sp[0].y, last.y);
      EXPECT_EQ(sp[0].vx, 0.0);
      EXPECT_EQ(sp[0].vy, 0.0);
    }
    if (sp[0].mode == DeployMode::hold) {
      EXPECT_EQ(sp[0].z, last.z);
    }
    if (sp[0].mode == DeployMode::land) {
      EXPECT_NEAR(sp[0].z, std::max(prev_z - 0.2 / 20.0, 0.0), 1e-12);
    }
    prev_z = sp[0].z;
    if (seen.empty() || seen.back() != sp[0].mode) seen.push_back(sp[0].mode);
  }
  // 10 s without a pose, the ramp down since 3.5 s: still LAND, the setpoint on the ground.
  const std::vector<DeployMode> want = {DeployMode::chase, DeployMode::hold, DeployMode::land};
  EXPECT_EQ(seen, want);
  EXPECT_EQ(sp[0].z, 0.0);
  EXPECT_EQ(d.mode(0), DeployMode::land);

  // Takeoff while the pose is lost: the drone is not in the air and not on the ground by its
  // pose; nothing changes.
  d.takeoff();
  // The pose comes back, on the ground (the others fly on): LANDED, and it stays on the ground.
  double now = last_pose_t + 10.0;  // the tick after the loop's last
  auto feed_back = [&](double at) {
    d.set_pose(0, DronePose{at, kSpread[0].x, kSpread[0].y, 0.0, 0.0});
    for (int32_t i = 1; i < 4; ++i)
      d.set_pose(i, DronePose{at, kSpread[static_cast<size_t>(i)].x, kSpread[static_cast<size_t>(i)].y, 0.5, 0.0});
  };
  for (int k = 0; k < 40; ++k, now += 0.05) {
    feed_back(now);
    d.tick(now, sp.data(), 3);
    EXPECT_EQ(sp[0].mode, k == 0 ? DeployMode::land : DeployMode::landed) << "tick " << k;
  }
  d.takeoff();
  feed_back(now);
  d.tick(now, sp.data(), 3);
  EXPECT_EQ(sp[0].mode, DeployMode::takeoff);
  EXPECT_EQ(sp[1].mode, DeployMode::chase);  // takeoff does not touch drones in the air
}

// A LANDED drone whose pose is stale when takeoff is called is not armed: its pose coming back
// later does not make it take off.
TEST_F(DeployTest, TakeoffDoesNotArmALandedDroneWithoutAFreshPose) {
  Policy policy = load();
  Deployment d(policy, cfg());
  std::vector<DeploySetpoint> sp(3);
  feed(d, 0.0, kSpread, 0.0);
  d.tick(0.0, sp.data(), 3);
  ASSERT_EQ(sp[0].mode, DeployMode::landed);
  // Only pursuer 0's pose stops; at 1 s it is stale, the others fresh.
  for (double now = 0.05; now < 1.01; now += 0.05) {
    for (int32_t i = 1; i < 4; ++i)
      d.set_pose(i, DronePose{now, kSpread[static_cast<size_t>(i)].x, kSpread[static_cast<size_t>(i)].y, 0.0, 0.0});
    d.tick(now, sp.data(), 3);
  }
  d.takeoff();
  double now = 1.05;
  for (int k = 0; k < 20; ++k, now += 0.05) {
    feed(d, now, kSpread, 0.0);
    d.tick(now, sp.data(), 3);
    EXPECT_EQ(sp[0].mode, DeployMode::landed) << "tick " << k;
    EXPECT_NE(sp[1].mode, DeployMode::landed) << "the control: a fresh LANDED drone was armed";
  }
  d.takeoff();  // now its pose is fresh
  feed(d, now, kSpread, 0.0);
  d.tick(now, sp.data(), 3);
  EXPECT_EQ(sp[0].mode, DeployMode::takeoff);
}

TEST_F(DeployTest, HoldKeepsTheLastCommandedPositionAndResumesWhenThePoseReturns) {
  Policy policy = load();
  DeployConfig c = cfg();
  Deployment d(policy, c);
  double t = fly_up(d, kSpread);
  std::vector<DeploySetpoint> sp(3);
  feed(d, t, kSpread);
  d.tick(t, sp.data(), 3);
  const DeploySetpoint last = sp[0];
  for (double now = t + 0.35; now < t + 1.4; now += 0.1) {
    d.tick(now, sp.data(), 3);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(sp[i].mode, DeployMode::hold);
    }
    EXPECT_EQ(sp[0].x, last.x);
    EXPECT_EQ(sp[0].y, last.y);
    EXPECT_EQ(sp[0].z, last.z);
  }
  feed(d, t + 1.4, kSpread);
  d.tick(t + 1.4, sp.data(), 3);
  EXPECT_EQ(sp[0].mode, DeployMode::chase);
}

// Issue 12: a policy whose actions are NaN (its world's extreme physics made the prediction
// Inf/Inf) gave "CHASE setpoint (nan, nan, 0.5)": std::clamp passes NaN through. Finite but huge
// weights still overflow float32 into Inf - Inf = NaN, so such a policy is the reproducer now:
// its pursuer HOLDs at its last finite setpoint, each such tick counted in setpoints_rejected.
std::string nan_acting_policy(const std::string& from, const std::string& to) {
  namespace L = dener::core::learn;
  const L::SafetensorsFile f = L::load_safetensors(from);
  std::map<std::string, std::vector<float>> data;
  std::vector<L::TensorView> views;
  const float big = std::numeric_limits<float>::max();
  for (const std::string& n : f.names()) {
    const auto b = f.bytes(n);
    std::vector<float>& v = data[n];
    v.resize(b.size() / sizeof(float));
    std::memcpy(v.data(), b.data(), b.size());
    // Actor 0 (pursuer 0): hidden units FLT_MAX, then FLT_MAX * FLT_MAX = Inf, and an output
    // layer of alternating signs sums +Inf and -Inf.
    if (n.rfind("actor.0.", 0) == 0) {
      const bool last = !f.has("actor.0.w" + std::to_string(n.back() - '0' + 1));
      for (size_t k = 0; k < v.size(); ++k) {
        if (n == "actor.0.w0") v[k] = 0.0f;
        else if (n == "actor.0.b0") v[k] = big;
        else if (n[8] == 'b') v[k] = 0.0f;
        else v[k] = last && k % 2 == 1 ? -big : big;
      }
    }
    views.push_back(L::TensorView{n, f.info(n).dtype, f.info(n).shape, v.data(), b.size()});
  }
  L::save_safetensors(to, views, f.metadata());
  return to;
}

TEST_F(DeployTest, ANonFiniteChaseSetpointHoldsAndIsCounted) {
  Policy policy = Policy::load(nan_acting_policy(dir_->file("p.safetensors"), dir_->file("nan.safetensors")));
  {
    std::vector<double> obs(static_cast<size_t>(policy.obs_dim(0)), 0.1);
    double u[2];
    policy.act(0, obs.data(), u);
    ASSERT_TRUE(std::isnan(u[0]) || std::isnan(u[1])) << "the reproducer must act NaN";
  }
  Deployment d(policy, cfg());
  double t = fly_up(d, kSpread);
  EXPECT_EQ(d.status().setpoints_rejected, 0) << "TAKEOFF never asks the policy";
  std::vector<DeploySetpoint> sp(3), last(3);
  feed(d, t, kSpread);
  d.tick(t, last.data(), 3);  // the first CHASE tick: pursuer 0's target is NaN
  for (int k = 1; k <= 5; ++k) {
    t += 0.05;
    feed(d, t, kSpread);
    d.tick(t, sp.data(), 3);
    for (const DeploySetpoint& s : sp) {
      EXPECT_TRUE(std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.z) && std::isfinite(s.vx) &&
                  std::isfinite(s.vy));
      expect_in_fence(s, cfg());
    }
    EXPECT_EQ(sp[0].mode, DeployMode::hold);
    EXPECT_EQ(sp[0].x, last[0].x);
    EXPECT_EQ(sp[0].y, last[0].y);
    EXPECT_EQ(sp[0].z, last[0].z);
    EXPECT_EQ(sp[0].vx, 0.0);
    EXPECT_EQ(sp[1].mode, DeployMode::chase) << "the other pursuers fly on";
    EXPECT_EQ(d.status().setpoints_rejected, k + 1);
  }
  d.land();  // LAND still ramps down from the held setpoint
  t += 0.05;
  feed(d, t, kSpread);
  d.tick(t, sp.data(), 3);
  EXPECT_EQ(sp[0].mode, DeployMode::land);
  EXPECT_TRUE(std::isfinite(sp[0].x) && std::isfinite(sp[0].z));
  EXPECT_LT(sp[0].z, last[0].z);
}

// ---------------------------------------------------------------------------------------------
// Rejected poses.

TEST_F(DeployTest, BadPosesAreRejectedCountedAndChangeNothing) {
  Policy policy = load();
  DeployConfig c = cfg();
  Deployment clean(policy, c), dirty(policy, c);
  double t = fly_up(clean, kSpread);
  fly_up(dirty, kSpread);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  struct Bad {
    int32_t drone;
    DronePose pose;
    const char* says;
  };
  const std::vector<Bad> bad = {
      {0, {t, nan, 0.0, 0.5, 0.0}, "not finite"},
      {1, {t, 0.0, inf, 0.5, 0.0}, "not finite"},
      {2, {t, 0.0, 0.0, 0.5, -inf}, "not finite"},
      {3, {nan, 0.0, 0.0, 0.5, 0.0}, "not finite"},
      {0, {t, 4.01, 0.0, 0.5, 0.0}, "out of range"},   // fence 3 + margin 1
      {0, {t, 0.0, -4.5, 0.5, 0.0}, "out of range"},
      {0, {t, 0.0, 0.0, 2.6, 0.0}, "out of range"},    // z fence 1.5 + 1
      {0, {t - 1.0, 0.0, 0.0, 0.5, 0.0}, "older"},     // behind the previous pose
      {4, {t, 0.0, 0.0, 0.5, 0.0}, "outside"},         // no such drone
      {-1, {t, 0.0, 0.0, 0.5, 0.0}, "outside"},
  };
  const auto before = dirty.status();
  for (const Bad& b : bad) {
    try {
      dirty.set_pose(b.drone, b.pose);
      ADD_FAILURE() << "accepted a bad pose (" << b.says << ")";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Errc::invalid_argument);
      EXPECT_NE(std::string(e.what()).find(b.says), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("drone " + std::to_string(b.drone)), std::string::npos) << e.what();
    }
  }
  const auto after = dirty.status();
  EXPECT_EQ(after.poses_rejected - before.poses_rejected, static_cast<int64_t>(bad.size()));
  EXPECT_EQ(after.poses_accepted, before.poses_accepted);
  EXPECT_EQ(after.poses_accepted, clean.status().poses_accepted);

  // Both controllers continue identically.
  std::vector<DeploySetpoint> a(3), b(3);
  for (int k = 0; k < 5; ++k) {
    const double now = t + 0.05 * k;
    std::vector<Vec2> xy = kSpread;
    xy[3] = Vec2{0.8 - 0.05 * k, 0.8};
    feed(clean, now, xy);
    feed(dirty, now, xy);
    clean.tick(now, a.data(), 3);
    dirty.tick(now, b.data(), 3);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(a[i].mode, b[i].mode);
      EXPECT_EQ(a[i].x, b[i].x);
      EXPECT_EQ(a[i].y, b[i].y);
      EXPECT_EQ(a[i].z, b[i].z);
      EXPECT_EQ(a[i].vx, b[i].vx);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Emergency stop.

TEST_F(DeployTest, EstopStopsEveryPursuerAtOnceUntilReleasedAndTakenOffAgain) {
  Policy policy = load();
  Deployment d(policy, cfg());
  double t = fly_up(d, kSpread);
  std::vector<DeploySetpoint> sp(3);
  d.estop(true);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(d.mode(i), DeployMode::estop);  // before any tick
  EXPECT_TRUE(d.status().estop);
  EXPECT_EQ(d.status().n_mode[static_cast<size_t>(DeployMode::estop)], 3);
  for (int k = 0; k < 20; ++k, t += 0.05) {
    feed(d, t, kSpread);
    d.tick(t, sp.data(), 3);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(sp[i].mode, DeployMode::estop);
      EXPECT_EQ(sp[i].vx, 0.0);
    }
  }
  try {
    d.takeoff();
    ADD_FAILURE() << "takeoff accepted during an emergency stop";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::state);
  }
  d.land();  // harmless, and no way out of ESTOP
  d.tick(t, sp.data(), 3);
  EXPECT_EQ(sp[0].mode, DeployMode::estop);

  // The motors stopped: the poses say the drones are on the ground when the stop is released.
  feed(d, t, kSpread, 0.0);
  d.tick(t, sp.data(), 3);
  t += 0.05;
  d.estop(false);
  EXPECT_FALSE(d.status().estop);
  for (int k = 0; k < 10; ++k, t += 0.05) {
    feed(d, t, kSpread, 0.0);
    d.tick(t, sp.data(), 3);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(sp[i].mode, DeployMode::landed);
  }
  fly_up(d, kSpread, t);
  EXPECT_EQ(d.mode(0), DeployMode::chase);
}

// ---------------------------------------------------------------------------------------------
// Takeoff and land ramps.

TEST_F(DeployTest, TakeoffAndLandRampZAtTheirSpeedsWithXYHeld) {
  Policy policy = load();
  DeployConfig c = cfg();
  c.takeoff_speed = 0.25;
  c.land_speed = 0.5;
  c.rate_hz = 25.0;
  c.altitude = 0.6;
  Deployment d(policy, c);
  std::vector<DeploySetpoint> sp(3);

  // Before takeoff: WAITING without a pose, LANDED with one, and no motion either way.
  d.tick(0.0, sp.data(), 3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(sp[i].mode, DeployMode::waiting);
  feed(d, 0.0, kSpread, 0.02);
  d.tick(0.0, sp.data(), 3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(sp[i].mode, DeployMode::landed);

  d.takeoff();
  double t = 0.0, z = 0.02;
  int climbing = 0;
  for (; climbing < 200; ++climbing, t += 0.04) {
    feed(d, t, kSpread, 0.02);  // no climb by the poses: the ramp is the setpoints' alone
    d.tick(t, sp.data(), 3);
    if (sp[0].mode != DeployMode::takeoff) break;
    z = std::min(z + 0.25 / 25.0, 0.6);
    EXPECT_NEAR(sp[0].z, z, 1e-12);
    EXPECT_EQ(sp[0].x, kSpread[0].x);
    EXPECT_EQ(sp[0].y, kSpread[0].y);
  }
  EXPECT_EQ(sp[0].mode, DeployMode::chase);
  // 0.58 m at 0.01 m per tick: 58 ticks (59 if rounding leaves the last one a hair short).
  EXPECT_GE(climbing, 58);
  EXPECT_LE(climbing, 59);

  d.land();
  for (int i = 0; i < 3; ++i) EXPECT_EQ(d.mode(i), DeployMode::land);
  t += 0.04;
  const DeploySetpoint top = sp[0];
  z = top.z;
  for (int k = 0; k < 200; ++k, t += 0.04) {
    feed(d, t, kSpread, sp[0].z);  // drones that follow their setpoints down
    d.tick(t, sp.data(), 3);
    if (sp[0].mode == DeployMode::landed) break;
    ASSERT_EQ(sp[0].mode, DeployMode::land);
    z = std::max(z - 0.5 / 25.0, 0.0);
    EXPECT_NEAR(sp[0].z, z, 1e-12);
    EXPECT_EQ(sp[0].x, top.x);
    EXPECT_EQ(sp[0].y, top.y);
  }
  EXPECT_EQ(sp[0].mode, DeployMode::landed);
  EXPECT_EQ(sp[0].z, 0.0);
  EXPECT_EQ(d.status().n_mode[static_cast<size_t>(DeployMode::landed)], 3);
}

TEST_F(DeployTest, TakeoffWaitsForAFreshPose) {
  Policy policy = load();
  Deployment d(policy, cfg());
  std::vector<DeploySetpoint> sp(3);
  d.takeoff();
  for (int k = 0; k < 5; ++k) {
    d.tick(0.05 * k, sp.data(), 3);
    EXPECT_EQ(sp[0].mode, DeployMode::waiting);
  }
  d.set_pose(0, DronePose{0.0, 0.1, 0.2, 0.0, 0.0});  // 0.25 s old at the next tick: fresh
  d.tick(0.25, sp.data(), 3);
  EXPECT_EQ(sp[0].mode, DeployMode::takeoff);
  EXPECT_EQ(sp[1].mode, DeployMode::waiting);
  d.set_pose(1, DronePose{0.0, 0.1, 0.2, 0.0, 0.0});  // 0.3+ s old: stale, no takeoff
  d.tick(0.35, sp.data(), 3);
  EXPECT_EQ(sp[1].mode, DeployMode::landed);
}

// ---------------------------------------------------------------------------------------------
// Poses that cannot be true (issue 15): stamped in the future, or a drone faster than it flies.

void expect_rejected(Deployment& d, int32_t drone, const DronePose& p, const char* says) {
  const auto before = d.status();
  try {
    d.set_pose(drone, p);
    ADD_FAILURE() << "accepted a pose that should be rejected (" << says << ")";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::invalid_argument);
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("drone " + std::to_string(drone)), std::string::npos) << e.what();
  }
  EXPECT_EQ(d.status().poses_rejected, before.poses_rejected + 1);
  EXPECT_EQ(d.status().poses_accepted, before.poses_accepted);
}

TEST_F(DeployTest, APoseStampedInTheFutureIsRejected) {
  Policy policy = load();
  DeployConfig c = cfg();  // 20 Hz: one period 0.05 s, max_pose_lead_s 0.05
  Deployment d(policy, c);
  double t = fly_up(d, kSpread);
  std::vector<DeploySetpoint> sp(3);
  feed(d, t, kSpread);
  d.tick(t, sp.data(), 3);
  ASSERT_EQ(sp[0].mode, DeployMode::chase);
  const DeploySetpoint before = sp[0];
  // The spoof of the issue: +30 s, far away: refused at once (beyond stale_hold_s + the lead).
  expect_rejected(d, 0, DronePose{t + 30.0, 2.0, 2.0, 0.5, 0.0}, "future");
  expect_rejected(d, 0, DronePose{t + 0.3 + 0.05 + 1e-6, kSpread[0].x, kSpread[0].y, 0.5, 0.0}, "max_pose_lead_s");
  // Just past the next tick's now + the lead: taken, then dropped by that tick, which uses the
  // pose of the previous tick instead (counted; it moved nothing).
  const auto rejected = d.status().poses_rejected;
  d.set_pose(0, DronePose{t + 0.05 + 0.05 + 1e-6, kSpread[0].x + 0.1, kSpread[0].y, 0.5, 0.0});
  d.tick(t + 0.05, sp.data(), 3);
  EXPECT_EQ(d.status().poses_rejected, rejected + 1);
  EXPECT_EQ(sp[0].mode, DeployMode::chase);
  EXPECT_LT(std::hypot(sp[0].x - before.x, sp[0].y - before.y), 0.05);
  // The true source goes on (nothing "newer" is left to be older than).
  d.set_pose(0, DronePose{t + 0.1, kSpread[0].x, kSpread[0].y, 0.5, 0.0});
  // Within the lead of the next tick: kept.
  d.set_pose(0, DronePose{t + 0.1 + 0.049, kSpread[0].x, kSpread[0].y, 0.5, 0.0});
  d.tick(t + 0.1, sp.data(), 3);
  EXPECT_EQ(d.status().poses_rejected, rejected + 1);
  // A caller whose loop stalled 0.3 s sets poses stamped 0.3 s after the latest tick: taken, and
  // used by the tick that follows (the clean DDS loop rejected such poses under load once).
  feed(d, t + 0.4, kSpread);
  d.tick(t + 0.4, sp.data(), 3);
  EXPECT_EQ(d.status().poses_rejected, rejected + 1);
  EXPECT_EQ(sp[0].mode, DeployMode::chase);
}

TEST_F(DeployTest, APoseFromTheFutureSetBeforeTheFirstTickIsDroppedThere) {
  Policy policy = load();
  Deployment d(policy, cfg());
  std::vector<DeploySetpoint> sp(3);
  d.takeoff();
  d.set_pose(0, DronePose{30.0, 0.0, 0.0, 0.0, 0.0});  // no clock yet: accepted
  d.set_pose(1, DronePose{0.0, 0.5, 0.0, 0.0, 0.0});
  EXPECT_EQ(d.status().poses_accepted, 2);
  d.tick(0.0, sp.data(), 3);
  EXPECT_EQ(d.status().poses_rejected, 1);
  EXPECT_EQ(sp[0].mode, DeployMode::waiting) << "a pose 30 s ahead must not count as fresh";
  EXPECT_EQ(sp[1].mode, DeployMode::takeoff);
  // Its true poses are taken at once (nothing "newer" is left to be older than).
  d.set_pose(0, DronePose{0.05, 0.0, 0.0, 0.0, 0.0});
  d.tick(0.05, sp.data(), 3);
  EXPECT_EQ(sp[0].mode, DeployMode::takeoff);
}

TEST_F(DeployTest, APoseFasterThanMaxPoseSpeedIsRejected) {
  Policy policy = load();
  DeployConfig c = cfg();
  c.max_pose_speed = 5.0;
  Deployment d(policy, c);
  double t = fly_up(d, kSpread);
  std::vector<DeploySetpoint> sp(3);
  feed(d, t, kSpread);
  d.tick(t, sp.data(), 3);
  const DeploySetpoint before = sp[0];
  const Vec2 p0 = kSpread[0];
  // A teleport: 1 m in 0.05 s (20 m/s), in x, and in z alone (3-D).
  expect_rejected(d, 0, DronePose{t + 0.05, p0.x + 1.0, p0.y, 0.5, 0.0}, "max_pose_speed");
  expect_rejected(d, 0, DronePose{t + 0.05, p0.x, p0.y, 1.5, 0.0}, "max_pose_speed");
  // The same time stamp must repeat the position.
  expect_rejected(d, 0, DronePose{t, p0.x + 0.01, p0.y, 0.5, 0.0}, "max_pose_speed");
  d.tick(t + 0.05, sp.data(), 3);
  EXPECT_LT(std::hypot(sp[0].x - before.x, sp[0].y - before.y), 0.2) << "a rejected pose steered the setpoint";
  // 2 m/s: accepted.
  d.set_pose(0, DronePose{t + 0.1, p0.x + 0.2, p0.y, 0.5, 0.0});
  // After a gap (stale: HOLD), the allowance grows with the gap's time: 2 m in 0.48 s is
  // 4.2 m/s (accepted), 2.97 m is 6.2 m/s (rejected), both from the last accepted pose.
  d.tick(t + 0.5, sp.data(), 3);
  EXPECT_EQ(sp[0].mode, DeployMode::hold);
  expect_rejected(d, 0, DronePose{t + 0.58, p0.x + 0.2 + 2.8, p0.y + 1.0, 0.5, 0.0}, "max_pose_speed");
  d.set_pose(0, DronePose{t + 0.58, p0.x + 0.2 + 1.6, p0.y + 1.2, 0.5, 0.0});
  EXPECT_EQ(d.status().poses_rejected, 4);
}

// ---------------------------------------------------------------------------------------------
// Tracking (issue 15): the poses, not the setpoints, say what a drone does.

TEST_F(DeployTest, ATrackingFailureHoldsThenLandsAndIsCounted) {
  Policy policy = load();
  DeployConfig c = cfg();
  c.max_tracking_error = 0.3;
  c.tracking_timeout_s = 1.0;
  Deployment d(policy, c);
  double t = fly_up(d, kSpread);
  std::vector<DeploySetpoint> sp(3);
  // Pursuer 1 sags to z 0.25 (0.25 m off, within the bound): it flies on, however long.
  // Pursuer 0 sags to z 0.15 (0.35 m off its setpoint at 0.5, still airborne).
  auto feed_sagging = [&](double at, double z0) {
    const double z[4] = {z0, 0.25, 0.5, 0.5};
    for (int32_t i = 0; i < 4; ++i)
      d.set_pose(i, DronePose{at, kSpread[static_cast<size_t>(i)].x, kSpread[static_cast<size_t>(i)].y, z[i], 0.0});
  };
  std::vector<DeployMode> seen;
  for (int k = 0; k < 100; ++k, t += 0.05) {
    feed_sagging(t, 0.15);
    d.tick(t, sp.data(), 3);
    if (seen.empty() || seen.back() != sp[0].mode) {
      seen.push_back(sp[0].mode);
      if (sp[0].mode == DeployMode::hold) {
        // The first tick off the bound is k = 0; failed once more than 1 s has passed.
        EXPECT_GE(k, 20);
        EXPECT_LE(k, 22);
      }
    }
    EXPECT_EQ(sp[1].mode, DeployMode::chase) << "tick " << k;
    EXPECT_EQ(sp[2].mode, DeployMode::chase) << "tick " << k;
  }
  const std::vector<DeployMode> want = {DeployMode::chase, DeployMode::hold, DeployMode::land};
  EXPECT_EQ(seen, want);
  EXPECT_EQ(d.status().tracking_failures, 1);
  EXPECT_EQ(sp[0].z, 0.0) << "the landing ramp is down";
  // Its pose says 0.15 m: not on the ground, so not LANDED; at 0.05 m it is.
  EXPECT_EQ(d.mode(0), DeployMode::land);
  feed_sagging(t, 0.05);
  d.tick(t, sp.data(), 3);
  EXPECT_EQ(d.mode(0), DeployMode::landed);
  EXPECT_EQ(d.status().tracking_failures, 1);
}

TEST_F(DeployTest, ADroneThatDoesNotLeaveTheGroundLands) {
  // The user's server that never moved the drones: TAKEOFF -> CHASE -> LANDED before; now each
  // pursuer fails once the ramp's time (0.5 m at 0.3 m/s) plus tracking_timeout_s has passed.
  Policy policy = load();
  DeployConfig c = cfg();
  c.tracking_timeout_s = 1.0;
  c.max_tracking_error = 1.0;  // more than the altitude: the ground rule alone must catch it
  Deployment d(policy, c);
  std::vector<DeploySetpoint> sp(3);
  d.takeoff();
  std::vector<DeployMode> seen;
  double failed_at = -1.0;
  for (int k = 0; k < 120; ++k) {
    const double t = 0.05 * k;
    feed(d, t, kSpread, 0.0);
    d.tick(t, sp.data(), 3);
    if (seen.empty() || seen.back() != sp[0].mode) seen.push_back(sp[0].mode);
    if (sp[0].mode == DeployMode::hold && failed_at < 0) failed_at = t;
  }
  const std::vector<DeployMode> want = {DeployMode::takeoff, DeployMode::chase, DeployMode::hold, DeployMode::land,
                                        DeployMode::landed};
  EXPECT_EQ(seen, want);
  EXPECT_GT(failed_at, 0.5 / 0.3 + 1.0);
  EXPECT_LT(failed_at, 0.5 / 0.3 + 1.0 + 0.1);
  EXPECT_EQ(d.status().tracking_failures, 3);
  EXPECT_EQ(d.status().n_mode[static_cast<size_t>(DeployMode::landed)], 3);
}

TEST_F(DeployTest, LandedComesFromThePosesNotFromTheRamp) {
  Policy policy = load();
  DeployConfig c = cfg();
  c.land_speed = 0.5;
  Deployment d(policy, c);
  double t = fly_up(d, kSpread);
  std::vector<DeploySetpoint> sp(3);
  d.land();
  // 3 s of fresh poses that stay at 0.5 m: the ramp is down after 1 s, the drones are not.
  for (int k = 0; k < 60; ++k, t += 0.05) {
    feed(d, t, kSpread);
    d.tick(t, sp.data(), 3);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(sp[i].mode, DeployMode::land) << "tick " << k;
  }
  EXPECT_EQ(sp[0].z, 0.0);
  // Poses lost while landing: LAND, however long.
  for (int k = 0; k < 60; ++k, t += 0.05) {
    d.tick(t, sp.data(), 3);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(sp[i].mode, DeployMode::land) << "tick " << k;
  }
  // Fresh poses on the ground: LANDED.
  for (int k = 0; k < 3; ++k, t += 0.05) {
    feed(d, t, kSpread, 0.0);
    d.tick(t, sp.data(), 3);
  }
  EXPECT_EQ(d.status().n_mode[static_cast<size_t>(DeployMode::landed)], 3);
}

TEST_F(DeployTest, EstopReleaseWithAnAirbornePoseIsNotLanded) {
  Policy policy = load();
  Deployment d(policy, cfg());
  double t = fly_up(d, kSpread);
  std::vector<DeploySetpoint> sp(3);
  d.estop(true);
  // Pursuer 0 stays in the air (a proxy that ignored the stop), pursuer 1 is down, and pursuer
  // 2's pose is lost.
  feed(d, t, kSpread);
  d.tick(t, sp.data(), 3);
  for (int k = 0; k < 10; ++k) {
    t += 0.05;
    d.set_pose(0, DronePose{t, kSpread[0].x, kSpread[0].y, 0.5, 0.0});
    d.set_pose(1, DronePose{t, kSpread[1].x, kSpread[1].y, 0.02, 0.0});
    d.tick(t, sp.data(), 3);
  }
  d.estop(false);
  EXPECT_EQ(d.mode(0), DeployMode::land) << "airborne by its pose";
  EXPECT_EQ(d.mode(1), DeployMode::landed);
  EXPECT_EQ(d.mode(2), DeployMode::land) << "stale: unknown, so not LANDED";
  t += 0.05;
  d.set_pose(0, DronePose{t, kSpread[0].x, kSpread[0].y, 0.5, 0.0});
  d.set_pose(1, DronePose{t, kSpread[1].x, kSpread[1].y, 0.02, 0.0});
  d.tick(t, sp.data(), 3);
  // Pursuer 0 ramps down from where it is; pursuer 2's setpoint is on the ground (a frozen pose
  // source must not lift a drone that is down).
  EXPECT_EQ(sp[0].mode, DeployMode::land);
  EXPECT_NEAR(sp[0].z, 0.5 - 0.3 / 20.0, 1e-12);
  EXPECT_EQ(sp[0].x, kSpread[0].x);
  EXPECT_EQ(sp[2].mode, DeployMode::land);
  EXPECT_EQ(sp[2].z, 0.0);
  EXPECT_EQ(sp[1].mode, DeployMode::landed);
  // LANDED once the poses say so.
  for (int k = 0; k < 60; ++k) {
    t += 0.05;
    feed(d, t, kSpread, 0.0);
    d.tick(t, sp.data(), 3);
  }
  for (int i = 0; i < 3; ++i) EXPECT_EQ(sp[i].mode, DeployMode::landed);
}

// ---------------------------------------------------------------------------------------------
// Arguments.

TEST_F(DeployTest, InvalidConfigsNameTheField) {
  Policy policy = load();
  struct Case {
    const char* field;
    void (*edit)(DeployConfig&);
  };
  const Case cases[] = {
      {"rate_hz", [](DeployConfig& c) { c.rate_hz = 0.0; }},
      {"rate_hz", [](DeployConfig& c) { c.rate_hz = std::nan(""); }},
      {"world_scale", [](DeployConfig& c) { c.world_scale = -1.0; }},
      {"fence_max[0]", [](DeployConfig& c) { c.fence_max[0] = c.fence_min[0]; }},
      {"fence_min[2]", [](DeployConfig& c) { c.fence_min[2] = std::numeric_limits<double>::infinity(); }},
      {"altitude", [](DeployConfig& c) { c.altitude = 2.0; }},
      {"altitude", [](DeployConfig& c) { c.altitude = 0.0; }},
      {"max_step", [](DeployConfig& c) { c.max_step = 0.0; }},
      {"stale_hold_s", [](DeployConfig& c) { c.stale_hold_s = -1.0; }},
      {"stale_land_s", [](DeployConfig& c) { c.stale_land_s = 0.1; }},
      {"takeoff_speed", [](DeployConfig& c) { c.takeoff_speed = 0.0; }},
      {"land_speed", [](DeployConfig& c) { c.land_speed = std::nan(""); }},
      {"pose_margin", [](DeployConfig& c) { c.pose_margin = -0.1; }},
      {"horizon_steps", [](DeployConfig& c) { c.horizon_steps = 0; }},
      {"max_pose_lead_s", [](DeployConfig& c) { c.max_pose_lead_s = -0.01; }},
      {"max_pose_speed", [](DeployConfig& c) { c.max_pose_speed = 0.0; }},
      {"max_tracking_error", [](DeployConfig& c) { c.max_tracking_error = std::nan(""); }},
      {"tracking_timeout_s", [](DeployConfig& c) { c.tracking_timeout_s = 0.0; }},
      {"landed_z", [](DeployConfig& c) { c.landed_z = 0.0; }},
      {"landed_z", [](DeployConfig& c) { c.landed_z = c.altitude; }},  // a flying drone would be down
  };
  for (const Case& k : cases) {
    DeployConfig c = cfg();
    k.edit(c);
    try {
      Deployment d(policy, c);
      ADD_FAILURE() << "accepted a bad " << k.field;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Errc::invalid_argument);
      EXPECT_NE(std::string(e.what()).find(k.field), std::string::npos) << e.what();
    }
  }
}

TEST_F(DeployTest, BadTicksAndObstaclesChangeNothing) {
  Policy policy = load();
  Deployment d(policy, cfg());
  std::vector<DeploySetpoint> sp(3);
  d.tick(1.0, sp.data(), 3);
  auto expect_error = [](auto&& call, Errc code, const char* says) {
    try {
      call();
      ADD_FAILURE() << "accepted (" << says << ")";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), code);
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  expect_error([&] { d.tick(0.5, sp.data(), 3); }, Errc::invalid_argument, "earlier");
  expect_error([&] { d.tick(std::nan(""), sp.data(), 3); }, Errc::invalid_argument, "not finite");
  expect_error([&] { d.tick(2.0, sp.data(), 2); }, Errc::buffer_too_small, "n_pursuers");
  EXPECT_EQ(d.status().ticks, 1);
  const double xy[4] = {0.0, 0.0, std::nan(""), 0.0};
  expect_error([&] { d.set_obstacles(xy, 4); }, Errc::invalid_argument, "xy[2]");
  expect_error([&] { d.set_obstacles(xy, 3); }, Errc::invalid_argument, "n_obstacles");
}

TEST_F(DeployTest, AcceptsAnMpeObservationPolicy) {
  // Accepted, though not decentralised (documented): its observation holds every drone.
  TrainerConfig c;
  c.hidden = 8;
  c.n_worlds = 1;
  c.n_threads = 1;
  c.replay_capacity = 100;
  c.batch_size = 8;
  c.learning_starts = 8;
  Trainer t(WorldConfig{}, c);
  dener::core::learn::export_policy(t, dir_->file("mpe.safetensors"));
  Policy p = Policy::load(dir_->file("mpe.safetensors"));
  Deployment d(p, dener::core::default_deploy_config(1.0));
  EXPECT_EQ(d.n_pursuers(), 3);
  EXPECT_EQ(d.n_drones(), 4);
}

}  // namespace
