// dener.hpp: Policy::evaluate (dener_policy_evaluate) against an independent evaluation written
// here from the public calls alone: World::reset(seed + k), Policy::act on every agent's own
// observation row, World::step, World::metrics and World::network_stats after every step. Both
// use the arithmetic dener.h documents (sums in step order times 1 / episode_length; means and
// population standard deviations over episodes), so the numbers must agree to the last bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "dener/dener.hpp"
#include "temp_dir.hpp"

namespace {

// One episode as a hand-written loop over the C ABI's world and policy calls.
dener_eval_episode play(dener::Policy& policy, dener::World& world, uint64_t seed) {
  const dener_world_info info = world.info();
  const auto stride = static_cast<size_t>(info.obs_stride);
  std::vector<double> actions(2 * static_cast<size_t>(info.n_agents));
  dener_eval_episode e{};
  world.reset(seed);
  for (int32_t t = 0; t < info.episode_length; ++t) {
    const std::vector<double> obs = world.observe();
    for (int32_t a = 0; a < info.n_agents; ++a) {
      const auto row = std::span<const double>(obs).subspan(static_cast<size_t>(a) * stride,
                                                            static_cast<size_t>(world.obs_dim(a)));
      policy.act(a, row, std::span<double>(actions).subspan(2 * static_cast<size_t>(a), 2));
    }
    world.step(actions);
    const dener_step_metrics m = world.metrics();
    const dener_network_stats n = world.network_stats();
    e.dist_min += m.dist_min;
    e.dist_mean += m.dist_mean;
    e.dist_max += m.dist_max;
    e.captures += static_cast<double>(m.captures);
    e.mean_degree += n.mean_degree;
    e.reach_share += n.reach_share;
  }
  const double inv_t = 1.0 / static_cast<double>(info.episode_length);
  e.dist_min *= inv_t;
  e.dist_mean *= inv_t;
  e.dist_max *= inv_t;
  e.mean_degree *= inv_t;
  e.reach_share *= inv_t;
  return e;
}

struct MeanStd {
  double mean = 0.0, std = 0.0;
};

MeanStd mean_std(const std::vector<dener_eval_episode>& rows, double dener_eval_episode::*field) {
  MeanStd r;
  for (const auto& e : rows) r.mean += e.*field;
  r.mean /= static_cast<double>(rows.size());
  if (rows.size() < 2) return r;
  double s = 0.0;
  for (const auto& e : rows) s += (e.*field - r.mean) * (e.*field - r.mean);
  r.std = std::sqrt(s / static_cast<double>(rows.size()));
  return r;
}

void expect_rows_equal(const dener_eval_episode& want, const dener_eval_episode& got, size_t k) {
  EXPECT_EQ(want.dist_min, got.dist_min) << "episode " << k;
  EXPECT_EQ(want.dist_mean, got.dist_mean) << "episode " << k;
  EXPECT_EQ(want.dist_max, got.dist_max) << "episode " << k;
  EXPECT_EQ(want.captures, got.captures) << "episode " << k;
  EXPECT_EQ(want.mean_degree, got.mean_degree) << "episode " << k;
  EXPECT_EQ(want.reach_share, got.reach_share) << "episode " << k;
}

void expect_stat(const std::vector<dener_eval_episode>& rows, double dener_eval_episode::*field, double mean,
                 double std, const char* name) {
  const MeanStd want = mean_std(rows, field);
  EXPECT_EQ(want.mean, mean) << name;
  EXPECT_EQ(want.std, std) << name;
}

// The library's report equals the hand-written evaluation of `episodes` episodes from `seed`.
void expect_matches_hand_written(dener::Policy& policy, const dener::WorldConfig& world_cfg, int64_t episodes,
                                 uint64_t seed, const dener::EvalReport& r) {
  dener::World world(world_cfg);
  std::vector<dener_eval_episode> want;
  for (int64_t k = 0; k < episodes; ++k) want.push_back(play(policy, world, seed + static_cast<uint64_t>(k)));
  ASSERT_EQ(r.episodes.size(), want.size());
  for (size_t k = 0; k < want.size(); ++k) expect_rows_equal(want[k], r.episodes[k], k);

  const dener_eval_report& s = r.summary;
  EXPECT_EQ(s.episodes, episodes);
  EXPECT_EQ(s.seed, seed);
  EXPECT_EQ(s.steps_per_episode, world.info().episode_length);
  using E = dener_eval_episode;
  expect_stat(want, &E::dist_min, s.dist_min_mean, s.dist_min_std, "dist_min");
  expect_stat(want, &E::dist_mean, s.dist_mean_mean, s.dist_mean_std, "dist_mean");
  expect_stat(want, &E::dist_max, s.dist_max_mean, s.dist_max_std, "dist_max");
  expect_stat(want, &E::captures, s.captures_mean, s.captures_std, "captures");
  expect_stat(want, &E::mean_degree, s.mean_degree_mean, s.mean_degree_std, "mean_degree");
  expect_stat(want, &E::reach_share, s.reach_share_mean, s.reach_share_std, "reach_share");
  int64_t captured = 0;
  for (const auto& e : want) captured += e.captures > 0.0 ? 1 : 0;
  EXPECT_EQ(s.capture_rate, static_cast<double>(captured) / static_cast<double>(episodes));
}

dener::EvalConfig eval_config(int64_t episodes, uint64_t seed) {
  return dener::EvalConfig{}.set(&dener_eval_config::episodes, episodes).set(&dener_eval_config::seed, seed);
}

// A briefly trained policy of `world` (an exported policy file, loaded back).
class CppEval : public ::testing::TestWithParam<int32_t> {
 protected:
  void SetUp() override {
    world_ = dener::WorldConfig{}
                 .set(&dener_world_config::n_pursuers, 4)
                 .set(&dener_world_config::n_obstacles, 2)
                 .set(&dener_world_config::episode_length, 15)
                 .set(&dener_world_config::obs_mode, GetParam())
                 .set(&dener_world_config::protocol, DENER_PROTOCOL_CR)
                 .set(&dener_world_config::d_cr, 0.8)
                 .set(&dener_world_config::seed, 4);
    auto cfg = dener::TrainerConfig{}
                   .set(&dener_trainer_config::hidden, 16)
                   .set(&dener_trainer_config::batch_size, 32)
                   .set(&dener_trainer_config::learning_starts, 60)
                   .set(&dener_trainer_config::replay_capacity, 2000)
                   .set(&dener_trainer_config::update_every, 10)
                   .set(&dener_trainer_config::n_threads, 1)
                   .set(&dener_trainer_config::seed, 3);
    dener::Trainer trainer(world_, cfg);
    trainer.train(12);
    path_ = dir_.path() / "policy.safetensors";
    trainer.export_policy(path_);
    policy_ = std::make_unique<dener::Policy>(path_);
  }

  dener::test::TempDir dir_;
  dener::WorldConfig world_;
  std::filesystem::path path_;
  std::unique_ptr<dener::Policy> policy_;
};

TEST_P(CppEval, ReportEqualsAHandWrittenEvaluationToTheLastBit) {
  const dener::EvalReport r = policy_->evaluate(eval_config(9, 1000));
  expect_matches_hand_written(*policy_, policy_->world_config(), 9, 1000, r);
  // Not a vacuous comparison: the episodes differ, the network has edges.
  EXPECT_NE(r.episodes[0].dist_mean, r.episodes[1].dist_mean);
  EXPECT_GT(r.summary.dist_mean_std, 0.0);
  EXPECT_GT(r.summary.mean_degree_mean, 0.0);
  for (const auto& e : r.episodes) {
    EXPECT_TRUE(std::isfinite(e.dist_max));
    EXPECT_GT(e.dist_min, 0.0);
    EXPECT_LE(e.dist_min, e.dist_mean);
    EXPECT_LE(e.dist_mean, e.dist_max);
  }
}

TEST_P(CppEval, AnotherCompatibleWorldEqualsItsHandWrittenEvaluation) {
  // A larger arena, kNN instead of CR and shorter episodes: the actors read the same layout.
  auto other = policy_->world_config();
  other->arena_half_size = 1.5;
  other->protocol = DENER_PROTOCOL_KNN;
  other->knn_k = 1;
  other->episode_length = 7;
  const dener::EvalReport r = policy_->evaluate(other, eval_config(5, 42));
  EXPECT_EQ(r.summary.steps_per_episode, 7);
  expect_matches_hand_written(*policy_, other, 5, 42, r);
}

TEST_P(CppEval, OneEpisodeHasZeroStandardDeviations) {
  const dener::EvalReport r = policy_->evaluate(eval_config(1, 1003));
  const dener::EvalReport four = policy_->evaluate(eval_config(4, 1000));
  ASSERT_EQ(r.episodes.size(), 1u);
  expect_rows_equal(four.episodes[3], r.episodes[0], 0);  // episode k is seed + k
  EXPECT_EQ(r.summary.dist_mean_mean, r.episodes[0].dist_mean);
  EXPECT_EQ(r.summary.dist_min_std, 0.0);
  EXPECT_EQ(r.summary.dist_mean_std, 0.0);
  EXPECT_EQ(r.summary.dist_max_std, 0.0);
  EXPECT_EQ(r.summary.captures_std, 0.0);
}

INSTANTIATE_TEST_SUITE_P(ObsModes, CppEval, ::testing::Values(DENER_OBS_MPE, DENER_OBS_LOCAL),
                         [](const auto& p) { return p.param == DENER_OBS_MPE ? "mpe" : "local"; });

// The wrapper's callback and error paths (the C ABI's are tests/capi/test_eval_c.c's).
class CppEvalCalls : public CppEval {};

TEST_P(CppEvalCalls, CallbackSeesEveryEpisodeAndCanStop) {
  std::vector<int64_t> seen;
  const dener::EvalReport r = policy_->evaluate(eval_config(3, 5), [&](int64_t episode, int64_t episodes) {
    EXPECT_EQ(episodes, 3);
    seen.push_back(episode);
    return dener::EvalControl::proceed;
  });
  EXPECT_EQ(seen, (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(r.episodes.size(), 3u);

  seen.clear();
  try {
    policy_->evaluate(eval_config(3, 5), [&](int64_t episode, int64_t) {
      seen.push_back(episode);
      return episode == 1 ? dener::EvalControl::stop : dener::EvalControl::proceed;
    });
    ADD_FAILURE() << "a stopped evaluation returned a report";
  } catch (const dener::Error& e) {
    EXPECT_EQ(e.status(), DENER_ERR_STATE);
    EXPECT_NE(std::string(e.what()).find("callback"), std::string::npos) << e.what();
  }
  EXPECT_EQ(seen, (std::vector<int64_t>{0, 1}));
}

TEST_P(CppEvalCalls, AnExceptionInTheCallbackIsRethrownAndThePolicyStaysUsable) {
  int calls = 0;
  EXPECT_THROW(policy_->evaluate(eval_config(4, 5),
                                 [&](int64_t episode, int64_t) -> dener::EvalControl {
                                   ++calls;
                                   if (episode == 2) throw std::logic_error("from the callback");
                                   return dener::EvalControl::proceed;
                                 }),
               std::logic_error);
  EXPECT_EQ(calls, 3);  // not called again after it threw
  EXPECT_EQ(policy_->evaluate(eval_config(2, 5)).episodes.size(), 2u);
}

TEST_P(CppEvalCalls, BadArgumentsThrowTheLibrarysErrors) {
  try {
    policy_->evaluate(eval_config(0, 5));
    ADD_FAILURE() << "0 episodes accepted";
  } catch (const dener::Error& e) {
    EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("episodes"), std::string::npos) << e.what();
  }
  auto other = policy_->world_config();
  other->n_pursuers += 1;
  try {
    policy_->evaluate(other, eval_config(2, 5));
    ADD_FAILURE() << "a world with another pursuer count accepted";
  } catch (const dener::Error& e) {
    EXPECT_EQ(e.status(), DENER_ERR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("world_cfg"), std::string::npos) << e.what();
  }
  dener::Policy moved = std::move(*policy_);
  EXPECT_THROW(policy_->evaluate(eval_config(1, 5)), dener::Error);  // a moved-from Policy is empty
  EXPECT_EQ(moved.evaluate(eval_config(1, 5)).episodes.size(), 1u);
}

TEST_P(CppEvalCalls, TheJsonReportIsTheCApisText) {
  const dener::EvalReport r = policy_->evaluate(eval_config(3, 5));
  const dener::WorldConfig world = policy_->world_config();
  const std::string text = dener::eval_report_json("the policy", world, r);

  size_t length = 0;
  dener::check(dener_eval_report_json("the policy", &world.c(), &r.summary, r.episodes.data(), r.episodes.size(),
                                      nullptr, 0, &length));
  std::string want(length + 1, '\0');
  dener::check(dener_eval_report_json("the policy", &world.c(), &r.summary, r.episodes.data(), r.episodes.size(),
                                      want.data(), want.size(), nullptr));
  want.resize(length);
  EXPECT_EQ(text, want);
  EXPECT_EQ(text.size(), length);  // no NUL left inside
  EXPECT_EQ(text.back(), '\n');
  EXPECT_NE(text.find("\"policy\": \"the policy\""), std::string::npos) << text;

  // Fewer rows than the summary's episodes: the library's size check.
  dener::EvalReport short_rows = r;
  short_rows.episodes.resize(2);
  try {
    dener::eval_report_json("the policy", world, short_rows);
    ADD_FAILURE() << "2 rows accepted for 3 episodes";
  } catch (const dener::Error& e) {
    EXPECT_EQ(e.status(), DENER_ERR_BUFFER_TOO_SMALL);
  }
  short_rows.episodes.clear();  // no rows at all: too small as well, never NULL
  EXPECT_THROW(dener::eval_report_json("the policy", world, short_rows), dener::Error);
}

INSTANTIATE_TEST_SUITE_P(Mpe, CppEvalCalls, ::testing::Values(DENER_OBS_MPE));

}  // namespace
