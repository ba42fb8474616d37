// dener.hpp: DeployConfig, Policy::deploy_config and Deployment (dener_deploy_*), checked against
// the C calls on a twin controller; the mechanics and every error path of the controller itself
// are tests/capi/test_deploy_c.c's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dener/dener.hpp"
#include "expect.hpp"
#include "temp_dir.hpp"

namespace {

using dener_test::expect_error;

static_assert(!std::is_copy_constructible_v<dener::Deployment>);
static_assert(std::is_nothrow_move_constructible_v<dener::Deployment>);
static_assert(std::is_nothrow_move_assignable_v<dener::Deployment>);

// An untrained policy of a 3 + 1 world with 2 obstacles in a 4 m x 4 m arena (L = 2).
class CppDeploy : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto world = dener::WorldConfig{}
                           .set(&dener_world_config::n_pursuers, 3)
                           .set(&dener_world_config::n_obstacles, 2)
                           .set(&dener_world_config::arena_half_size, 2.0)
                           .set(&dener_world_config::obs_mode, DENER_OBS_LOCAL);
    const auto cfg = dener::TrainerConfig{}
                         .set(&dener_trainer_config::hidden, 16)
                         .set(&dener_trainer_config::batch_size, 32)
                         .set(&dener_trainer_config::learning_starts, 40)
                         .set(&dener_trainer_config::replay_capacity, 1000)
                         .set(&dener_trainer_config::n_threads, 1);
    const dener::Trainer trainer(world, cfg);
    path_ = dir_.path() / "policy.safetensors";
    trainer.export_policy(path_);
  }

  // Drone i's pose at time t: the pursuers on a circle, the evader crossing.
  static dener_deploy_pose pose_at(int32_t i, double t) {
    const double a = 0.4 * t + 2.1 * i;
    return dener_deploy_pose{t, i < 3 ? 1.2 * std::cos(a) : -1.5 + 0.3 * t, i < 3 ? 1.2 * std::sin(a) : 0.2, 0.05,
                             0.0};
  }

  dener::test::TempDir dir_;
  std::filesystem::path path_;
};

TEST_F(CppDeploy, ConfigsAreTheLibrarysDefaults) {
  const dener::DeployConfig plain;
  EXPECT_EQ(plain->struct_size, sizeof(dener_deploy_config));
  EXPECT_EQ(plain->rate_hz, 20.0);
  EXPECT_EQ(plain->fence_min[0], -1.0);  // L = 1 without a policy
  EXPECT_EQ(plain->fence_max[2], 1.5);

  const dener::Policy policy(path_);
  const dener::DeployConfig cfg = policy.deploy_config();
  EXPECT_EQ(cfg->struct_size, sizeof(dener_deploy_config));
  EXPECT_EQ(cfg->fence_min[0], -2.0);  // the policy's arena
  EXPECT_EQ(cfg->fence_min[1], -2.0);
  EXPECT_EQ(cfg->fence_max[1], 2.0);
  EXPECT_EQ(cfg->fence_max[2], 1.5);
  EXPECT_EQ(cfg->rate_hz, plain->rate_hz);
  EXPECT_EQ(cfg->max_step, plain->max_step);

  const auto changed = dener::DeployConfig{}.set(&dener_deploy_config::rate_hz, 50.0);
  EXPECT_EQ(changed->rate_hz, 50.0);
  EXPECT_EQ(changed->altitude, plain->altitude);

  dener::Policy moved(path_);
  const dener::Policy taken = std::move(moved);
  EXPECT_EQ(expect_error([&] { (void)moved.deploy_config(); }).status(), DENER_ERR_NULL_POINTER);
}

TEST_F(CppDeploy, TicksLikeTheCApi) {
  dener::Policy policy(path_);
  dener::Policy twin_policy(path_);
  dener::Deployment d(policy);
  dener_deploy* twin = nullptr;
  const dener::DeployConfig cfg = twin_policy.deploy_config();
  dener::check(dener_deploy_create(twin_policy.get(), &cfg.c(), &twin));

  const dener::DeployCounts n = d.counts();
  EXPECT_EQ(n.n_pursuers, 3);
  EXPECT_EQ(n.n_evaders, 1);
  EXPECT_EQ(n.n_obstacles, 2);
  const std::vector<double> obstacles = {0.5, 0.5, -0.5, -0.5};
  d.set_obstacles(obstacles);
  dener::check(dener_deploy_obstacles_set(twin, obstacles.data(), obstacles.size()));
  d.takeoff();
  dener::check(dener_deploy_takeoff(twin));

  std::vector<dener_deploy_setpoint> got(3), want(3);
  for (int k = 0; k < 40; ++k) {  // takeoff ramps 0.05 -> 0.5 m in 30 ticks, then CHASE
    const double t = 0.05 * k;
    for (int32_t i = 0; i < 4; ++i) {
      const dener_deploy_pose p = pose_at(i, t);
      d.set_pose(i, p);
      dener::check(dener_deploy_pose_set(twin, i, &p));
    }
    d.tick(t, got);
    dener::check(dener_deploy_tick(twin, t, want.data(), want.size()));
    ASSERT_EQ(std::memcmp(got.data(), want.data(), got.size() * sizeof got[0]), 0) << "tick " << k;
  }
  EXPECT_EQ(got[0].mode, DENER_DEPLOY_CHASE);
  d.estop();
  d.tick(2.0, got);
  EXPECT_EQ(got[0].mode, DENER_DEPLOY_ESTOP);
  const dener_deploy_status s = d.status();
  EXPECT_EQ(s.ticks, 41);
  EXPECT_EQ(s.poses_accepted, 160);
  EXPECT_NE(s.estop, 0);
  EXPECT_EQ(s.n_mode[DENER_DEPLOY_ESTOP], 3);
  dener_deploy_destroy(twin);
}

TEST_F(CppDeploy, ErrorsAreThrownAndARejectedPoseIsCounted) {
  dener::Policy policy(path_);
  const dener::Error bad = expect_error(
      [&] { dener::Deployment(policy, dener::DeployConfig{}.set(&dener_deploy_config::rate_hz, 0.0)); });
  EXPECT_EQ(bad.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(bad.what()).find("rate_hz"), std::string::npos) << bad.what();

  dener::Deployment d(policy);
  const dener::Error nan =
      expect_error([&] { d.set_pose(0, dener_deploy_pose{0.0, std::nan(""), 0.0, 0.0, 0.0}); });
  EXPECT_EQ(nan.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(nan.what()).find("not finite"), std::string::npos) << nan.what();
  EXPECT_EQ(d.status().poses_rejected, 1);
  EXPECT_EQ(d.status().poses_accepted, 0);

  std::vector<dener_deploy_setpoint> two(2);
  EXPECT_EQ(expect_error([&] { d.tick(0.0, two); }).status(), DENER_ERR_BUFFER_TOO_SMALL);
  EXPECT_EQ(expect_error([&] { d.tick(0.0, {}); }).status(), DENER_ERR_BUFFER_TOO_SMALL);  // empty: never NULL
  EXPECT_EQ(expect_error([&] { d.set_obstacles(std::vector<double>{1.0}); }).status(), DENER_ERR_INVALID_ARGUMENT);
  d.estop();
  EXPECT_EQ(expect_error([&] { d.takeoff(); }).status(), DENER_ERR_STATE);
  d.estop(false);
  d.takeoff();

  dener::Deployment moved = std::move(d);
  EXPECT_FALSE(d);
  EXPECT_TRUE(moved);
  EXPECT_EQ(expect_error([&] { (void)d.status(); }).status(), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(moved.status().poses_rejected, 1);
}

}  // namespace
