// dener.hpp: TrainerConfig, Trainer (train with a C++ callback, exceptions from it, act,
// save/load) and the configs' chained set().
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dener/dener.hpp"
#include "expect.hpp"
#include "temp_dir.hpp"

namespace {

using dener_test::Contains;
using dener_test::expect_error;

// 2 pursuers, 1 evader, 1 obstacle, 10-step episodes: small enough to train in milliseconds.
dener::WorldConfig tiny_world() {
  return dener::WorldConfig{}
      .set(&dener_world_config::n_pursuers, 2)
      .set(&dener_world_config::n_obstacles, 1)
      .set(&dener_world_config::episode_length, 10)
      .set(&dener_world_config::seed, 7);
}

// Updates start after 4 episodes of 2 worlds (80 transitions), one round every 10 steps.
dener::TrainerConfig tiny_trainer() {
  return dener::TrainerConfig{}
      .set(&dener_trainer_config::hidden, 16)
      .set(&dener_trainer_config::batch_size, 32)
      .set(&dener_trainer_config::learning_starts, 80)
      .set(&dener_trainer_config::replay_capacity, 2000)
      .set(&dener_trainer_config::update_every, 10)
      .set(&dener_trainer_config::n_worlds, 2)
      .set(&dener_trainer_config::n_threads, 1)
      .set(&dener_trainer_config::seed, 3);
}

std::vector<double> first_observation(const dener::Trainer& t) {
  dener::World w(t.world_config());
  return w.observe();
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// ---------------------------------------------------------------------------------------------
// Configs
// ---------------------------------------------------------------------------------------------

TEST(CppTrainerConfig, DefaultsAreTheLibrarys) {
  dener_trainer_config c{};
  ASSERT_EQ(dener_trainer_config_default(&c, sizeof c), DENER_OK);
  const dener::TrainerConfig cfg;
  EXPECT_EQ(std::memcmp(&cfg.c(), &c, sizeof c), 0);
  EXPECT_EQ(cfg->struct_size, sizeof(dener_trainer_config));
}

TEST(CppTrainerConfig, SetChangesOnlyThatField) {
  const dener::TrainerConfig base;
  dener::TrainerConfig cfg;
  dener::TrainerConfig& same = cfg.set(&dener_trainer_config::gamma, 0.5).set(&dener_trainer_config::hidden, 8);
  EXPECT_EQ(&same, &cfg);
  EXPECT_EQ(cfg->gamma, 0.5);
  EXPECT_EQ(cfg->hidden, 8);
  dener_trainer_config expect = base.c();
  expect.gamma = 0.5;
  expect.hidden = 8;
  EXPECT_EQ(std::memcmp(&cfg.c(), &expect, sizeof expect), 0);

  dener::WorldConfig w;
  w.set(&dener_world_config::protocol, DENER_PROTOCOL_CR).set(&dener_world_config::d_cr, 0.4);
  EXPECT_EQ(w->protocol, DENER_PROTOCOL_CR);
  EXPECT_EQ(w->d_cr, 0.4);
  dener::VecEnvConfig v;
  v.set(&dener_vecenv_config::n_worlds, 3);
  EXPECT_EQ(v->n_worlds, 3);
}

TEST(CppTrainerConfig, ValidateNamesTheField) {
  dener::TrainerConfig cfg;
  EXPECT_NO_THROW(cfg.validate());
  cfg.set(&dener_trainer_config::gamma, 1.5);
  const dener::Error e = expect_error([&] { cfg.validate(); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_TRUE(Contains(e.what(), "gamma"));

  dener::TrainerConfig size;
  size->struct_size = 3;
  EXPECT_EQ(expect_error([&] { size.validate(); }).status(), DENER_ERR_STRUCT_SIZE);
}

// ---------------------------------------------------------------------------------------------
// Trainer
// ---------------------------------------------------------------------------------------------

TEST(CppTrainer, BadConfigsThrowNamingTheField) {
  dener::TrainerConfig bad = tiny_trainer();
  bad.set(&dener_trainer_config::layers, 9);
  dener::Error e = expect_error([&] { dener::Trainer t(tiny_world(), bad); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_TRUE(Contains(e.what(), "layers"));
  EXPECT_TRUE(Contains(e.what(), "dener_trainer_create"));

  dener::WorldConfig world = tiny_world();
  world.set(&dener_world_config::dt, -1.0);
  e = expect_error([&] { dener::Trainer t(world, tiny_trainer()); });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_TRUE(Contains(e.what(), "dt"));
}

TEST(CppTrainer, ReportsTheConfigsItRunsWith) {
  const dener::Trainer t(tiny_world(), tiny_trainer());
  EXPECT_EQ(std::memcmp(&t.world_config().c(), &tiny_world().c(), sizeof(dener_world_config)), 0);
  EXPECT_EQ(std::memcmp(&t.config().c(), &tiny_trainer().c(), sizeof(dener_trainer_config)), 0);
  const dener::TrainerProgress p = t.progress();
  EXPECT_EQ(p.episodes, 0);
  EXPECT_EQ(p.env_steps, 0);
  EXPECT_EQ(p.update_rounds, 0);
}

TEST(CppTrainer, TrainCallsTheCallbackOncePerEpisodeInOrder) {
  dener::Trainer t(tiny_world(), tiny_trainer());
  std::vector<int64_t> seen;
  t.train(12, [&](const dener_episode_metrics& m) {
    seen.push_back(m.episode);
    EXPECT_TRUE(std::isfinite(m.dist_mean));
    EXPECT_LE(m.dist_min, m.dist_mean);
    EXPECT_LE(m.dist_mean, m.dist_max);
    return dener::TrainControl::proceed;
  });
  ASSERT_EQ(seen.size(), 12u);
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], static_cast<int64_t>(i));
  const dener::TrainerProgress p = t.progress();
  EXPECT_EQ(p.episodes, 12);
  EXPECT_EQ(p.env_steps, 12 * 10);  // 12 episodes of 10 steps, one transition per world-step
  // learning_starts (80 transitions) is passed after 8 of the 12 episodes: some rounds ran.
  EXPECT_GT(p.update_rounds, 0);

  // No callback at all.
  t.train(2);
  EXPECT_EQ(t.progress().episodes, 14);
}

TEST(CppTrainer, StopEndsTrainingAfterTheCurrentStep) {
  dener::Trainer t(tiny_world(), tiny_trainer());
  int calls = 0;
  t.train(100, [&](const dener_episode_metrics& m) {
    ++calls;
    return m.episode == 2 ? dener::TrainControl::stop : dener::TrainControl::proceed;
  });
  // Two worlds finish together: episodes 2 and 3 belong to the same step, so both are reported.
  EXPECT_EQ(calls, 4);
  EXPECT_EQ(t.progress().episodes, 4);
}

TEST(CppTrainer, AnExceptionInTheCallbackStopsTrainingAndIsRethrown) {
  dener::Trainer t(tiny_world(), tiny_trainer());
  int calls = 0;
  try {
    t.train(100, [&](const dener_episode_metrics& m) -> dener::TrainControl {
      ++calls;
      if (m.episode == 4) throw std::out_of_range("user error at episode 4");
      return dener::TrainControl::proceed;
    });
    ADD_FAILURE() << "train did not rethrow";
  } catch (const std::out_of_range& e) {
    EXPECT_STREQ(e.what(), "user error at episode 4");
  }
  // The callback is not called again after it threw, not even for the step's other world.
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(t.progress().episodes, 6);

  // Any type is carried, and the trainer stays usable.
  EXPECT_THROW(t.train(2, [](const dener_episode_metrics&) -> dener::TrainControl { throw 42; }), int);
  EXPECT_EQ(t.progress().episodes, 8);
  t.train(2);
  EXPECT_EQ(t.progress().episodes, 10);
}

TEST(CppTrainer, TrainRejectsANonPositiveCount) {
  dener::Trainer t(tiny_world(), tiny_trainer());
  bool called = false;
  const dener::Error e = expect_error([&] {
    t.train(0, [&](const dener_episode_metrics&) {
      called = true;
      return dener::TrainControl::proceed;
    });
  });
  EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_TRUE(Contains(e.what(), "episodes"));
  EXPECT_FALSE(called);
  EXPECT_EQ(t.progress().episodes, 0);
}

TEST(CppTrainer, ActIsDeterministicWithoutExplorationAndChecksSizes) {
  dener::Trainer t(tiny_world(), tiny_trainer());
  t.train(10);
  const std::vector<double> obs = first_observation(t);
  const std::vector<double> a = t.act(obs), b = t.act(obs);
  ASSERT_EQ(a.size(), 3u * 2u);
  EXPECT_TRUE(same_bits(a, b));
  for (double u : a) {
    EXPECT_GE(u, -1.0);
    EXPECT_LE(u, 1.0);
  }
  const std::vector<double> noisy = t.act(obs, true);
  EXPECT_FALSE(same_bits(a, noisy));

  std::vector<double> short_obs(obs.begin(), obs.end() - 1), out(6);
  dener::Error e = expect_error([&] { t.act(short_obs, out); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);
  EXPECT_TRUE(Contains(e.what(), "obs"));
  std::vector<double> short_out(5);
  e = expect_error([&] { t.act(obs, short_out); });
  EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);
  EXPECT_TRUE(Contains(e.what(), "actions"));
}

TEST(CppTrainer, SaveAndLoadContinueWhereItStopped) {
  dener::test::TempDir dir;
  dener::Trainer t(tiny_world(), tiny_trainer());
  t.train(10);
  t.save(dir.path() / "ckpt.safetensors");

  dener::Trainer r = dener::Trainer::load(dir.path() / "ckpt.safetensors");
  const std::vector<double> obs = first_observation(t);
  EXPECT_TRUE(same_bits(t.act(obs), r.act(obs)));
  EXPECT_EQ(r.progress().episodes, 10);
  EXPECT_EQ(r.progress().update_rounds, t.progress().update_rounds);

  // Resuming is bit-identical (the replay buffer was saved).
  t.train(4);
  r.train(4);
  EXPECT_TRUE(same_bits(t.act(obs), r.act(obs)));

  const dener::Error e = expect_error([&] { (void)dener::Trainer::load(dir.path() / "missing.safetensors"); });
  EXPECT_EQ(e.status(), DENER_ERR_IO);
  EXPECT_TRUE(Contains(e.what(), "missing.safetensors"));
}

TEST(CppTrainer, IsMoveOnlyAndAMovedFromTrainerThrows) {
  static_assert(!std::is_copy_constructible_v<dener::Trainer>);
  static_assert(!std::is_copy_assignable_v<dener::Trainer>);
  static_assert(std::is_nothrow_move_constructible_v<dener::Trainer>);
  dener::Trainer a(tiny_world(), tiny_trainer());
  dener_trainer* raw = a.get();
  dener::Trainer b(std::move(a));
  EXPECT_EQ(b.get(), raw);
  EXPECT_FALSE(static_cast<bool>(a));  // NOLINT(bugprone-use-after-move): the point of the test
  EXPECT_EQ(expect_error([&] { (void)a.progress(); }).status(), DENER_ERR_NULL_POINTER);
  dener::Trainer c(tiny_world(), tiny_trainer());
  c = std::move(b);
  EXPECT_EQ(c.get(), raw);
}

}  // namespace
