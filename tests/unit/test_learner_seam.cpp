// The learner seam (core/learn/learner.hpp), with a fake learner that records how the Trainer
// drives it: per vector step one act(rollout) for every world, then one store() of that very
// step (the same obs and actions, the final observation of a finished episode, truncation
// flags), then update() exactly while update_ready(); episode metrics take the learner's
// progress and noise; a checkpoint round trip gives the learner back its own tensors through
// the TensorReader, and its progress through the trainer's counters; the policy file holds the
// actors it wrote. And make_learner refuses an algorithm it does not know.
#include <gtest/gtest.h>

#include "temp_dir.hpp"

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dener/core/error.hpp"
#include "dener/core/learn/checkpoint.hpp"
#include "dener/core/learn/learner.hpp"
#include "dener/core/learn/policy.hpp"
#include "dener/core/learn/safetensors.hpp"
#include "dener/core/learn/trainer.hpp"
#include "dener/core/world.hpp"

namespace {

using dener::core::Errc;
using dener::core::Error;
using dener::core::Rng;
using dener::core::ThreadPool;
using dener::core::WorldConfig;
using namespace dener::core::learn;
using dener::test::TempDir;

constexpr int32_t kWorlds = 3;
constexpr int32_t kEpisodeLength = 5;
constexpr int kUpdateEvery = 2;  // the fake's schedule: one update after every second store

WorldConfig tiny_world() {
  WorldConfig w;  // 3 pursuers, 1 evader, 2 obstacles
  w.episode_length = kEpisodeLength;
  return w;
}

TrainerConfig tiny_trainer(bool state) {
  TrainerConfig c;
  c.n_worlds = kWorlds;
  c.critic_input = state ? CriticInput::state : CriticInput::obs;
  c.seed = 4;
  return c;
}

struct Call {
  char what;  // 'a' act, 's' store, 'u' update
  ActMode mode = ActMode::deterministic;
  int32_t n_worlds = 0;
  int64_t episode = 0;
  std::vector<uint8_t> truncated;
};

// Counts and checks its calls; its "state" is the counters and a few weights it saves.
class FakeLearner final : public Learner {
 public:
  FakeLearner(const AgentLayout& layout, const TrainerConfig& cfg)
      : layout_(layout), state_(cfg.critic_input == CriticInput::state), weights_{0.5f, -0.25f, 2.0f} {}

  void act(const double* obs, int32_t n_worlds, ActMode mode, int64_t episode, Rng& rng,
           double* actions) override {
    calls.push_back(Call{'a', mode, n_worlds, episode, {}});
    const size_t n_obs = static_cast<size_t>(n_worlds) * obs_len();
    const size_t n_act = static_cast<size_t>(n_worlds) * act_len();
    for (size_t k = 0; k < n_act; ++k) actions[k] = std::tanh(0.1 * static_cast<double>(k) + 1e-3 * rng.normal());
    if (mode != ActMode::rollout) return;
    last_obs_.assign(obs, obs + n_obs);
    last_act_.assign(actions, actions + n_act);
  }
  double noise_std(int64_t episode) const override { return 0.5 + 0.01 * static_cast<double>(episode); }

  bool needs_state() const override { return state_; }

  void store(const VecTransition& s) override {
    calls.push_back(Call{'s', ActMode::rollout, s.n_worlds, 0, {}});
    calls.back().truncated.assign(s.truncated, s.truncated + s.n_worlds);
    const size_t n_obs = static_cast<size_t>(s.n_worlds) * obs_len();
    // The step act() acted on, with the actions it returned.
    EXPECT_EQ(std::vector<double>(s.obs, s.obs + n_obs), last_obs_);
    EXPECT_EQ(std::vector<double>(s.actions, s.actions + last_act_.size()), last_act_);
    EXPECT_NE(s.rewards, nullptr);
    for (int32_t b = 0; b < s.n_worlds; ++b) EXPECT_EQ(s.terminated[b], 0) << "time limits are truncations";
    EXPECT_EQ(s.state != nullptr, state_);
    EXPECT_EQ(s.next_state != nullptr, state_);
    // Within an episode, this step starts where the last one ended (obs and global state).
    if (!last_next_obs_.empty() && !last_truncated_) {
      EXPECT_EQ(std::vector<double>(s.obs, s.obs + n_obs), last_next_obs_);
      if (state_) {
        EXPECT_EQ(std::vector<double>(s.state, s.state + last_next_state_.size()), last_next_state_);
      }
    }
    last_next_obs_.assign(s.next_obs, s.next_obs + n_obs);
    if (state_) {
      const size_t sl = static_cast<size_t>(4 * layout_.n_agents + 4);  // 4A + 2M, M = 2 obstacles
      last_next_state_.assign(s.next_state, s.next_state + static_cast<size_t>(s.n_worlds) * sl);
    }
    last_truncated_ = s.truncated[0] != 0;
    ++stores_;
    since_update_ += s.n_worlds;
  }
  bool update_ready() const override { return since_update_ >= kUpdateEvery * kWorlds; }
  void update(Rng&, ThreadPool&) override {
    calls.push_back(Call{'u', ActMode::rollout, 0, 0, {}});
    since_update_ -= kUpdateEvery * kWorlds;
    ++rounds_;
    weights_[0] += 1.0f;
  }

  LearnerProgress progress() const override {
    const double r = static_cast<double>(rounds_);
    return LearnerProgress{since_update_, rounds_, Losses{0.5 * r, -r}};
  }
  void restore_progress(const LearnerProgress& p) override {
    since_update_ = p.since_update;
    rounds_ = p.rounds;
    restored_losses = p.losses;
  }

  void save(TensorWriter& w, bool include_storage) const override {
    w.add<float>("fake.weights", {3}, std::vector<float>(weights_.begin(), weights_.end()));
    if (include_storage) w.add<int64_t>("fake.storage", {1}, {stores_});
    save_actors(w);
  }
  void load(const TensorReader& r) override {
    const std::vector<float> v = r.read<float>("fake.weights", {3});
    weights_.assign(v.begin(), v.end());
    stores_ = r.has("fake.storage") ? r.read<int64_t>("fake.storage", {1})[0] : 0;
    loaded = true;
  }
  // One actor per agent: a single linear layer, weights 0.01 * (agent + 1).
  void save_actors(TensorWriter& w) const override {
    for (int32_t i = 0; i < layout_.n_agents; ++i) {
      const int32_t d = layout_.obs_dim[static_cast<size_t>(i)];
      w.add<float>("actor." + std::to_string(i) + ".w0", {2, d},
                   std::vector<float>(static_cast<size_t>(2 * d), 0.01f * static_cast<float>(i + 1)));
      w.add<float>("actor." + std::to_string(i) + ".b0", {2}, {0.0f, 0.1f});
    }
  }
  std::vector<ActorUnit> actor_units() const override {
    std::vector<ActorUnit> units;
    for (int32_t i = 0; i < layout_.n_agents; ++i) {
      const int32_t d = layout_.obs_dim[static_cast<size_t>(i)];
      units.push_back(ActorUnit{{i}, d, {d, 2}});
    }
    return units;
  }

  const std::vector<float>& weights() const { return weights_; }
  int64_t stores() const { return stores_; }

  std::vector<Call> calls;
  bool loaded = false;
  Losses restored_losses;

 private:
  size_t obs_len() const { return static_cast<size_t>(layout_.n_agents * layout_.obs_stride); }
  size_t act_len() const { return static_cast<size_t>(layout_.n_agents) * 2; }

  AgentLayout layout_;
  bool state_;
  std::vector<float> weights_;
  int64_t stores_ = 0, rounds_ = 0, since_update_ = 0;
  std::vector<double> last_obs_, last_act_, last_next_obs_, last_next_state_;
  bool last_truncated_ = false;
};

std::unique_ptr<Learner> make_fake(const AgentLayout& layout, const TrainerConfig& cfg) {
  return std::make_unique<FakeLearner>(layout, cfg);
}

FakeLearner& fake_of(Trainer& t) { return dynamic_cast<FakeLearner&>(t.learner()); }

// ---------------------------------------------------------------------------------------------

TEST(LearnerSeam, TrainerActsStoresAndUpdatesInOrderOncePerVectorStep) {
  for (bool state : {true, false}) {
    SCOPED_TRACE(state ? "with global state" : "without global state");
    Trainer t(tiny_world(), tiny_trainer(state), make_fake);
    std::vector<EpisodeMetrics> ms;
    t.train(2 * kWorlds, [&](const EpisodeMetrics& m) {
      ms.push_back(m);
      return false;
    });
    const std::vector<Call>& calls = fake_of(t).calls;
    // 2 episodes of 5 steps per world: 10 vector steps, an update after steps 2, 4, .., 10.
    std::string order;
    for (const Call& c : calls) order += c.what;
    EXPECT_EQ(order, "asasuasasuasasuasasuasasu");
    int step = 0;
    for (const Call& c : calls) {
      if (c.what == 'a') {
        EXPECT_EQ(c.mode, ActMode::rollout);
        EXPECT_EQ(c.n_worlds, kWorlds);
        EXPECT_EQ(c.episode, step < kEpisodeLength ? 0 : kWorlds) << "the episode count when the batch began";
      } else if (c.what == 's') {
        EXPECT_EQ(c.n_worlds, kWorlds);
        const uint8_t last = (step + 1) % kEpisodeLength == 0 ? 1 : 0;
        EXPECT_EQ(c.truncated, std::vector<uint8_t>(kWorlds, last)) << "step " << step;
        ++step;
      }
    }
    EXPECT_EQ(t.env_steps(), 10 * kWorlds);
    EXPECT_EQ(t.update_rounds(), 5);
    // Metrics report the learner's progress and its noise for the batch's first episode.
    ASSERT_EQ(ms.size(), 6u);
    EXPECT_EQ(ms[0].update_rounds, 2);  // after step 5: updates after steps 2 and 4
    EXPECT_EQ(ms[0].critic_loss, 1.0);
    EXPECT_EQ(ms[0].actor_loss, -2.0);
    EXPECT_EQ(ms[0].noise_std, 0.5);
    EXPECT_EQ(ms[5].update_rounds, 5);
    EXPECT_EQ(ms[5].noise_std, 0.5 + 0.01 * kWorlds);
  }
}

TEST(LearnerSeam, ActOutsideTrainingIsDeterministicOrExploringForOneWorld) {
  Trainer t(tiny_world(), tiny_trainer(true), make_fake);
  std::vector<double> obs(static_cast<size_t>(t.layout().n_agents * t.layout().obs_stride), 0.1);
  std::vector<double> act(static_cast<size_t>(2 * t.layout().n_agents));
  t.act(obs.data(), act.data(), false);
  t.act(obs.data(), act.data(), true);
  const std::vector<Call>& calls = fake_of(t).calls;
  ASSERT_EQ(calls.size(), 2u);
  EXPECT_EQ(calls[0].mode, ActMode::deterministic);
  EXPECT_EQ(calls[1].mode, ActMode::explore);
  EXPECT_EQ(calls[1].n_worlds, 1);
}

TEST(LearnerSeam, CheckpointGivesTheLearnerBackItsTensorsAndProgress) {
  TempDir dir;
  Trainer t(tiny_world(), tiny_trainer(true), make_fake);
  t.train(kWorlds, nullptr);  // 5 steps: 2 updates, one store towards the next
  const std::string with = dir.file("with.safetensors"), without = dir.file("without.safetensors");
  save_checkpoint(t, with, true);
  save_checkpoint(t, without, false);

  const SafetensorsFile f = load_safetensors(with);
  EXPECT_TRUE(f.has("fake.weights"));
  EXPECT_TRUE(f.has("fake.storage"));
  EXPECT_FALSE(load_safetensors(without).has("fake.storage"));
  EXPECT_EQ(f.metadata_value("replay"), "included");
  EXPECT_EQ(f.i64("trainer.counters", {4}), (std::vector<int64_t>{kWorlds, 5 * kWorlds, kWorlds, 2}));
  EXPECT_EQ(f.f64("trainer.losses", {2}), (std::vector<double>{1.0, -2.0}));

  const std::unique_ptr<Trainer> r = load_checkpoint(with, make_fake);
  FakeLearner& back = fake_of(*r);
  EXPECT_TRUE(back.loaded);
  EXPECT_EQ(back.weights(), fake_of(t).weights());
  EXPECT_EQ(back.weights()[0], 2.5f) << "two updates moved it";
  EXPECT_EQ(back.stores(), 5);
  const LearnerProgress p = back.progress();
  EXPECT_EQ(p.since_update, kWorlds);
  EXPECT_EQ(p.rounds, 2);
  EXPECT_EQ(back.restored_losses.critic, 1.0);
  EXPECT_EQ(back.restored_losses.actor, -2.0);
  EXPECT_EQ(r->episodes(), kWorlds);
  EXPECT_EQ(r->env_steps(), 5 * kWorlds);
  EXPECT_TRUE(back.calls.empty()) << "loading acts, stores and updates nothing";
  EXPECT_EQ(fake_of(*load_checkpoint(without, make_fake)).stores(), 0) << "no storage in the file";

  // The policy file holds the actors the learner wrote.
  export_policy(t, dir.file("policy.safetensors"));
  Policy pol = Policy::load(dir.file("policy.safetensors"));
  ASSERT_EQ(pol.n_agents(), 4);
  std::vector<double> o(static_cast<size_t>(pol.obs_dim(3)), 1.0);
  double a[2];
  pol.act(3, o.data(), a);
  EXPECT_NEAR(a[0], std::tanh(0.04 * pol.obs_dim(3)), 1e-6);
  EXPECT_NEAR(a[1], std::tanh(0.04 * pol.obs_dim(3) + 0.1), 1e-6);
}

TEST(LearnerSeam, MakeLearnerRefusesAnUnknownAlgorithm) {
  const dener::core::World probe(tiny_world());
  AgentLayout l;
  l.n_agents = probe.n_agents();
  l.n_pursuers = probe.n_pursuers();
  l.obs_stride = probe.obs_stride();
  for (int32_t i = 0; i < l.n_agents; ++i) l.obs_dim.push_back(probe.obs_dim(i));
  l.state_len = state_len(tiny_world());
  TrainerConfig c = tiny_trainer(true);
  EXPECT_NE(make_learner(l, c), nullptr);
  c.algorithm = static_cast<Algorithm>(7);
  try {
    (void)make_learner(l, c);
    ADD_FAILURE() << "algorithm 7 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Errc::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("algorithm"), std::string::npos) << e.what();
  }
}

}  // namespace
