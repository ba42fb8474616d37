// dener.hpp: Policy (load, world_config, act) on policies a Trainer exported, and its errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "dener/dener.hpp"
#include "expect.hpp"
#include "temp_dir.hpp"

namespace {

using dener_test::Contains;
using dener_test::expect_error;

class CppPolicy : public ::testing::Test {
 protected:
  void SetUp() override {
    world_ = dener::WorldConfig{}
                 .set(&dener_world_config::n_pursuers, 3)
                 .set(&dener_world_config::n_obstacles, 2)
                 .set(&dener_world_config::episode_length, 10)
                 .set(&dener_world_config::obs_mode, DENER_OBS_LOCAL);
    auto cfg = dener::TrainerConfig{}
                   .set(&dener_trainer_config::hidden, 16)
                   .set(&dener_trainer_config::batch_size, 32)
                   .set(&dener_trainer_config::learning_starts, 40)
                   .set(&dener_trainer_config::replay_capacity, 1000)
                   .set(&dener_trainer_config::update_every, 10)
                   .set(&dener_trainer_config::n_threads, 1);
    trainer_ = std::make_unique<dener::Trainer>(world_, cfg);
    trainer_->train(8);
    path_ = dir_.path() / "policy.safetensors";
    trainer_->export_policy(path_);
  }

  // The bytes of the exported policy file.
  std::string bytes() const {
    std::ifstream in(path_, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  std::filesystem::path write(const std::string& name, const std::string& data) const {
    const auto p = dir_.path() / name;
    std::ofstream(p, std::ios::binary) << data;
    return p;
  }

  dener::test::TempDir dir_;
  dener::WorldConfig world_;
  std::unique_ptr<dener::Trainer> trainer_;
  std::filesystem::path path_;
};

TEST_F(CppPolicy, KnowsItsWorldConfig) {
  const dener::Policy p(path_);
  EXPECT_EQ(std::memcmp(&p.world_config().c(), &world_.c(), sizeof(dener_world_config)), 0);
}

// The exported actors act as the trainer's deterministic actors do, each agent on its own row.
// Tolerance: the trainer evaluates a batch (GEMM), the policy one sample (GEMV); float32 sums may
// round differently in the last bits (see tests/unit/test_checkpoint.cpp), never by 1e-6.
TEST_F(CppPolicy, ActsLikeTheTrainersDeterministicActors) {
  dener::Policy p(path_);
  dener::World w(p.world_config());
  const dener_world_info info = w.info();
  const auto stride = static_cast<size_t>(info.obs_stride);
  double gap = 0.0;
  for (int t = 0; t < 10; ++t) {
    const std::vector<double> obs = w.observe();
    const std::vector<double> joint = trainer_->act(obs);
    std::vector<double> actions(joint.size());
    for (int32_t a = 0; a < info.n_agents; ++a) {
      const std::span<const double> row(obs.data() + static_cast<size_t>(a) * stride, stride);
      const std::array<double, 2> u = p.act(a, row.first(static_cast<size_t>(w.obs_dim(a))));
      for (size_t k = 0; k < 2; ++k) {
        gap = std::max(gap, std::abs(u[k] - joint[2 * static_cast<size_t>(a) + k]));
        actions[2 * static_cast<size_t>(a) + k] = u[k];
      }
    }
    w.step(actions);
  }
  EXPECT_LE(gap, 1e-6);
}

TEST_F(CppPolicy, RejectsBadAgentsAndShortBuffers) {
  dener::Policy p(path_);
  dener::World w(p.world_config());
  const std::vector<double> obs = w.observe();
  const auto dim = static_cast<size_t>(w.obs_dim(0));

  dener::Error e = expect_error([&] { (void)p.act(4, obs); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_TRUE(Contains(e.what(), "agent"));
  e = expect_error([&] { (void)p.act(-1, obs); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);

  e = expect_error([&] { (void)p.act(0, std::span<const double>(obs).first(dim - 1)); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);
  EXPECT_TRUE(Contains(e.what(), "obs"));
  std::array<double, 1> one{};
  e = expect_error([&] { p.act(0, std::span<const double>(obs).first(dim), one); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);
  EXPECT_TRUE(Contains(e.what(), "action"));

  std::vector<double> nan_obs(obs.begin(), obs.begin() + static_cast<std::ptrdiff_t>(dim));
  nan_obs[1] = std::nan("");
  e = expect_error([&] { (void)p.act(0, nan_obs); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
}

TEST_F(CppPolicy, MissingFilesAreIoErrors) {
  const dener::Error e = expect_error([&] { dener::Policy p(dir_.path() / "nope.safetensors"); });
  EXPECT_EQ(e.status(), DENER_ERR_IO);
  EXPECT_TRUE(Contains(e.what(), "nope.safetensors"));
  EXPECT_EQ(expect_error([&] { dener::Policy p(dir_.path()); }).status(), DENER_ERR_IO);  // a directory
  EXPECT_EQ(expect_error([&] { dener::Policy p(""); }).status(), DENER_ERR_INVALID_ARGUMENT);
}

TEST_F(CppPolicy, CorruptOrTruncatedFilesAreFormatErrors) {
  const std::string good = bytes();
  ASSERT_GT(good.size(), 64u);
  const auto truncated = write("truncated.safetensors", good.substr(0, good.size() / 2));
  dener::Error e = expect_error([&] { dener::Policy p(truncated); });
  EXPECT_EQ(e.status(), DENER_ERR_FORMAT);
  EXPECT_TRUE(Contains(e.what(), "truncated.safetensors"));

  const auto garbage = write("garbage.safetensors", std::string(100, 'x'));
  EXPECT_EQ(expect_error([&] { dener::Policy p(garbage); }).status(), DENER_ERR_FORMAT);

  const auto empty = write("empty.safetensors", "");
  EXPECT_EQ(expect_error([&] { dener::Policy p(empty); }).status(), DENER_ERR_FORMAT);
}

TEST_F(CppPolicy, ACheckpointLoadsAsAPolicy) {
  trainer_->save(dir_.path() / "ckpt.safetensors", false);
  dener::Policy from_ckpt(dir_.path() / "ckpt.safetensors");
  dener::Policy from_policy(path_);
  dener::World w(world_);
  const std::vector<double> obs = w.observe();
  EXPECT_EQ(from_ckpt.act(0, obs), from_policy.act(0, obs));
}

TEST_F(CppPolicy, IsMoveOnly) {
  static_assert(!std::is_copy_constructible_v<dener::Policy>);
  static_assert(std::is_nothrow_move_assignable_v<dener::Policy>);
  dener::Policy a(path_);
  dener::Policy b(std::move(a));
  EXPECT_FALSE(static_cast<bool>(a));  // NOLINT(bugprone-use-after-move): the point of the test
  EXPECT_TRUE(static_cast<bool>(b));
  const dener::Error e = expect_error([&] { (void)a.world_config(); });
  EXPECT_EQ(e.status(), DENER_ERR_NULL_POINTER);
}

}  // namespace
