// The world against trajectories recorded from the original MPE code (simple_tag, unmodified):
// positions, velocities, observations and unshaped rewards after each of 40 steps.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "dener/core/world.hpp"

namespace {

using dener::core::Vec2;
using dener::core::World;
using dener::core::WorldConfig;
using nlohmann::json;

// The reference drifts by up to 6e-12 when its start is perturbed by 1e-15 (contacts amplify
// rounding), so 1e-12 would test the rounding, not the physics.
constexpr double kTol = 1e-9;

const json& reference() {
  static const json data = [] {
    std::ifstream in(std::string(DENER_TEST_DATA_DIR) + "/mpe_physics.json");
    if (!in) throw std::runtime_error("cannot open mpe_physics.json");
    return json::parse(in);
  }();
  return data;
}

std::vector<Vec2> points(const json& rows) {
  std::vector<Vec2> out;
  for (const auto& r : rows) out.push_back(Vec2{r.at(0).get<double>(), r.at(1).get<double>()});
  return out;
}

WorldConfig config_for(const json& c) {
  const json& k = reference().at("constants");
  WorldConfig cfg;
  cfg.n_pursuers = c.at("n_pursuers");
  cfg.n_evaders = c.at("n_evaders");
  cfg.n_obstacles = c.at("n_obstacles");
  cfg.dt = k.at("dt");
  cfg.damping = k.at("damping");
  cfg.contact_force = k.at("contact_force");
  cfg.contact_margin = k.at("contact_margin");
  cfg.mass = k.at("mass");
  cfg.pursuer_radius = k.at("pursuer").at("radius");
  cfg.pursuer_accel = k.at("pursuer").at("accel");
  cfg.pursuer_max_speed = k.at("pursuer").at("max_speed");
  cfg.evader_radius = k.at("evader").at("radius");
  cfg.evader_accel = k.at("evader").at("accel");
  cfg.evader_max_speed = k.at("evader").at("max_speed");
  cfg.obstacle_radius = k.at("obstacle").at("radius");
  cfg.obs_mode = dener::core::ObsMode::mpe;
  cfg.reward_mode = dener::core::RewardMode::mpe;
  return cfg;
}

// Parameter: (case index, use the grid path). The grid is what large worlds use; the reference
// cases are small, so the all-pairs path is their default.
class MpeReference : public ::testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(MpeReference, ReproducesEveryStep) {
  const auto [index, grid] = GetParam();
  const json& c = reference().at("cases").at(index);
  SCOPED_TRACE(c.at("name").get<std::string>());
  World world(config_for(c));
  if (grid) world.set_brute_force_limit(0);
  const auto pos0 = points(c.at("initial").at("agents_pos"));
  const auto vel0 = points(c.at("initial").at("agents_vel"));
  const auto obs0 = points(c.at("initial").at("landmarks_pos"));
  world.set_state(pos0.data(), vel0.data(), obs0.empty() ? nullptr : obs0.data());

  const json& exp = c.at("expected");
  const int32_t na = world.n_agents();
  const int32_t stride = world.obs_stride();
  std::vector<double> obs(static_cast<size_t>(na) * stride);
  const auto& steps = c.at("u");
  ASSERT_EQ(steps.size(), 40u);
  for (size_t t = 0; t < steps.size(); ++t) {
    std::vector<double> u;
    for (const auto& a : steps[t]) {
      u.push_back(a.at(0));
      u.push_back(a.at(1));
    }
    ASSERT_EQ(u.size(), static_cast<size_t>(2 * na));
    world.step(u.data());
    world.observe(obs.data(), stride);

    for (int32_t i = 0; i < na; ++i) {
      const auto& p = exp.at("agents_pos").at(t).at(i);
      const auto& v = exp.at("agents_vel").at(t).at(i);
      ASSERT_NEAR(world.positions()[i].x, p.at(0).get<double>(), kTol) << "step " << t << " agent " << i;
      ASSERT_NEAR(world.positions()[i].y, p.at(1).get<double>(), kTol) << "step " << t << " agent " << i;
      ASSERT_NEAR(world.velocities()[i].x, v.at(0).get<double>(), kTol) << "step " << t << " agent " << i;
      ASSERT_NEAR(world.velocities()[i].y, v.at(1).get<double>(), kTol) << "step " << t << " agent " << i;

      const auto& o = exp.at("obs_mpe").at(t).at(i);
      ASSERT_EQ(static_cast<int32_t>(o.size()), world.obs_dim(i)) << "obs size, agent " << i;
      for (size_t k = 0; k < o.size(); ++k)
        ASSERT_NEAR(obs[static_cast<size_t>(i) * stride + k], o.at(k).get<double>(), kTol)
            << "step " << t << " agent " << i << " obs[" << k << "]";
      for (int32_t k = static_cast<int32_t>(o.size()); k < stride; ++k)
        ASSERT_EQ(obs[static_cast<size_t>(i) * stride + k], 0.0) << "padding must be zero";

      ASSERT_NEAR(world.rewards()[i], exp.at("reward_mpe_unshaped").at(t).at(i).get<double>(), kTol)
          << "step " << t << " agent " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllCases, MpeReference, ::testing::Combine(::testing::Range(0, 24), ::testing::Bool()),
                         [](const testing::TestParamInfo<std::tuple<int, bool>>& p) {
                           return "case" + std::to_string(std::get<0>(p.param)) +
                                  (std::get<1>(p.param) ? "_grid" : "_allpairs");
                         });

TEST(MpeReferenceFile, HasTheExpectedCases) {
  EXPECT_EQ(reference().at("format"), "dener-mpe-physics-v1");
  EXPECT_EQ(reference().at("cases").size(), 24u);
}

// Some reference steps must actually involve contacts, or the test would not check them.
TEST(MpeReferenceFile, ExercisesContactsAndRewards) {
  int nonzero_rewards = 0;
  for (const auto& c : reference().at("cases"))
    for (const auto& step : c.at("expected").at("reward_mpe_unshaped"))
      for (const auto& r : step) nonzero_rewards += r.get<double>() != 0.0;
  EXPECT_GT(nonzero_rewards, 10);
}

}  // namespace
