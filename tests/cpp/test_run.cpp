// dener.hpp: RunConfig and Run (create, train with a callback that stops or throws, open and
// continue, evaluate with and without a callback, the borrowed TrainerView), checked against a
// run trained in one go.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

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
  EXPECT_EQ(run.trainer().progress().episodes, 12);
}

TEST(Run, TheTrainerViewReadsTheRunsTrainerAndCannotTrainIt) {
  const dener::test::TempDir tmp;
  dener::Run run = dener::Run::create(tmp.path() / "run", tiny_world(), tiny_trainer(), tiny_run());
  const dener::TrainerView t = run.trainer();
  ASSERT_TRUE(t);
  EXPECT_EQ(t.progress().episodes, 0);
  EXPECT_EQ(t.world_config()->n_pursuers, 2);
  EXPECT_EQ(t.config()->hidden, 16);
  run.train(4);
  const dener::TrainerProgress p = run.trainer().progress();
  EXPECT_EQ(p.episodes, run.info().episodes);
  EXPECT_GT(p.env_steps, 0);
  // The run trains its trainer: the C call on the borrowed handle is refused.
  try {
    dener::check(dener_trainer_train(t.get(), 2, nullptr, nullptr));
    FAIL() << "a run's trainer trained on its own";
  } catch (const dener::Error& e) {
    EXPECT_EQ(e.status(), DENER_ERR_STATE);
  }
  EXPECT_THROW(dener::TrainerView{}.progress(), dener::Error);  // an empty view: NULL handle
}

TEST(Run, EvaluateCallbackSeesEveryEpisodeAndCanStop) {
  const dener::test::TempDir tmp;
  dener::Run run = dener::Run::create(tmp.path() / "run", tiny_world(), tiny_trainer(), tiny_run());
  run.train();
  std::vector<int64_t> seen;
  const auto eval = dener::EvalConfig{}.set(&dener_eval_config::episodes, 3);
  try {
    run.evaluate(&eval, [&](int64_t episode, int64_t episodes) {
      EXPECT_EQ(episodes, 3);
      seen.push_back(episode);
      return episode == 1 ? dener::EvalControl::stop : dener::EvalControl::proceed;
    });
    FAIL() << "a stopped evaluation returned a report";
  } catch (const dener::Error& e) {
    EXPECT_EQ(e.status(), DENER_ERR_STATE);
  }
  EXPECT_EQ(seen, (std::vector<int64_t>{0, 1}));
  EXPECT_FALSE(std::filesystem::exists(tmp.path() / "run" / "eval.json"));  // not written when stopped

  EXPECT_THROW(run.evaluate(nullptr, [](int64_t, int64_t) -> dener::EvalControl { throw std::logic_error("x"); }),
               std::logic_error);
  seen.clear();
  const dener_eval_report r = run.evaluate(nullptr, [&](int64_t episode, int64_t) {
    seen.push_back(episode);
    return dener::EvalControl::proceed;
  });
  EXPECT_EQ(r.episodes, 2);  // the run config's eval_episodes
  EXPECT_EQ(seen, (std::vector<int64_t>{0, 1}));
  EXPECT_TRUE(std::filesystem::exists(tmp.path() / "run" / "eval.json"));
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
