// dener.hpp: RunConfig and Run (create, train with a callback that stops or throws, open and
// continue, evaluate), checked against a run trained in one go.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "dener/dener.hpp"
#include "temp_dir.hpp"

namespace {

dener::WorldConfig tiny_world() {
  return dener::WorldConfig{}
      .set(&dener_world_config::n_pursuers, 2)
      .set(&dener_world_config::n_obstacles, 1)
      .set(&dener_world_config::episode_length, 10);
}

dener::TrainerConfig tiny_trainer() {
  return dener::TrainerConfig{}
      .set(&dener_trainer_config::hidden, 16)
      .set(&dener_trainer_config::batch_size, 32)
      .set(&dener_trainer_config::learning_starts, 40)
      .set(&dener_trainer_config::replay_capacity, 1000)
      .set(&dener_trainer_config::update_every, 10)
      .set(&dener_trainer_config::n_worlds, 2);
}

dener::RunConfig tiny_run() {
  return dener::RunConfig{}
      .set(&dener_run_config::episodes, 12)
      .set(&dener_run_config::checkpoint_every, 4)
      .set(&dener_run_config::eval_episodes, 2);
}

std::string read(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(Run, ThrownFromTheCallbackStopsAndContinuesExactly) {
  const dener::test::TempDir tmp;
  const auto straight = tmp.path() / "straight", resumed = tmp.path() / "resumed";
  dener::Run::create(straight, tiny_world(), tiny_trainer(), tiny_run()).train();
  {
    dener::Run run = dener::Run::create(resumed, tiny_world(), tiny_trainer(), tiny_run(), R"({"by": "gtest"})");
    EXPECT_THROW(run.train(0,
                           [](const dener_episode_metrics& m) {
                             if (m.episode == 2) throw std::runtime_error("stop here");
                             return dener::TrainControl::proceed;
                           }),
                 std::runtime_error);
    const dener_run_info info = run.info();
    EXPECT_EQ(info.episodes, 4);  // the step of episodes 2 and 3, then the final checkpoint
    EXPECT_EQ(info.checkpoint_episode, 4);
  }
  dener::Run run = dener::Run::open(resumed);
  EXPECT_EQ(run.config()->episodes, 12);
  EXPECT_EQ(run.train().episodes, 12);
  EXPECT_EQ(read(resumed / "checkpoint.safetensors"), read(straight / "checkpoint.safetensors"));
  EXPECT_EQ(read(resumed / "policy.safetensors"), read(straight / "policy.safetensors"));
  const dener_eval_report r = run.evaluate();
  EXPECT_EQ(r.episodes, 2);
  int64_t episodes = 0;
  dener::check(dener_trainer_progress_get(run.trainer(), &episodes, nullptr, nullptr));
  EXPECT_EQ(episodes, 12);
}

TEST(Run, ErrorsAreThrown) {
  const dener::test::TempDir tmp;
  try {
    dener::Run::open(tmp.path() / "none");
    FAIL() << "no error";
  } catch (const dener::Error& e) {
    EXPECT_EQ(e.status(), DENER_ERR_IO);
  }
  EXPECT_THROW(dener::RunConfig{}.set(&dener_run_config::episodes, 0).validate(), dener::Error);
}

}  // namespace
