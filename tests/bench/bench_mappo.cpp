// MAPPO training (issue 18, item 5): env steps per second while training, and the share of the
// time that goes to the update rounds (Trainer::time_profile), on 1 and 2 threads.
//
// Setting: quick_knn's world (the library's defaults: 3 pursuers, 1 evader, 2 obstacles, kNN
// k = 2, 25-step episodes), MAPPO's defaults (2 x 64, rollouts of 800 steps of 4 worlds =
// 3,200 transitions per agent, 10 epochs of one minibatch, a team unit per side). One iteration
// is one rollout and its update: 128 episodes.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "dener/core/config.hpp"
#include "dener/core/learn/trainer.hpp"

namespace {

using dener::core::WorldConfig;
using namespace dener::core::learn;

double phases(const Trainer::TimeProfile& p) { return p.act + p.env + p.store + p.update + p.episode; }

// state.range(0): the trainer's threads (worlds' steps and the update's column blocks).
void BM_MappoTraining(benchmark::State& state) {
  TrainerConfig c;
  c.algorithm = Algorithm::mappo;
  c.n_worlds = 4;
  c.n_threads = static_cast<int32_t>(state.range(0));
  Trainer t(WorldConfig{}, c);
  const int64_t per_rollout = int64_t{c.ppo_rollout_length} * c.n_worlds / 25;  // episodes
  t.train(per_rollout, nullptr);  // warm-up: the update's scratch reaches its sizes
  const Trainer::TimeProfile p0 = t.time_profile();
  const int64_t steps0 = t.env_steps();
  for (auto _ : state) t.train(per_rollout, nullptr);
  const Trainer::TimeProfile p1 = t.time_profile();
  const double steps = static_cast<double>(t.env_steps() - steps0);
  state.counters["env_steps/s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
  state.counters["update_share"] = (p1.update - p0.update) / (phases(p1) - phases(p0));
  state.counters["rounds"] = static_cast<double>(t.update_rounds());
}

}  // namespace

BENCHMARK(BM_MappoTraining)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
