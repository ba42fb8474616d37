// The training loop itself (Trainer::train): vector steps, storing and a few small update
// rounds, so that the loop's own work (acting, stepping, the stop checks) is a visible share.
// BM_TrainLoop trains without a stop poll (dener_trainer_train without a stop callback);
// BM_TrainLoopPolled with one that never stops, polled at its default rate (what `dener train`
// and the Python binding set). Issue 12: the stop checks must not make the loop measurably
// slower. Each iteration trains 8 more episodes of one trainer (4 worlds of the default world,
// 25 steps): 50 vector steps and 8 update rounds of batch 256 through 2 x 64 units.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "dener/core/config.hpp"
#include "dener/core/learn/trainer.hpp"

namespace {

using dener::core::WorldConfig;
using namespace dener::core::learn;

TrainerConfig loop_trainer() {
  TrainerConfig c;
  c.n_worlds = 4;
  c.n_threads = 1;
  c.batch_size = 256;
  c.learning_starts = 256;
  c.update_every = 25;
  c.replay_capacity = 100000;
  return c;
}

void train_loop(benchmark::State& state, bool polled) {
  Trainer t(WorldConfig{}, loop_trainer());
  int64_t polls = 0;
  if (polled) t.set_stop_poll([&] { return ++polls < 0; });
  t.train(8, nullptr);  // past learning_starts: every iteration has its update rounds
  for (auto _ : state) t.train(8, nullptr);
  state.counters["episodes/s"] = benchmark::Counter(8.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  benchmark::DoNotOptimize(polls);
}

void BM_TrainLoop(benchmark::State& state) { train_loop(state, false); }
void BM_TrainLoopPolled(benchmark::State& state) { train_loop(state, true); }

}  // namespace

BENCHMARK(BM_TrainLoop)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_TrainLoopPolled)->Unit(benchmark::kMillisecond)->MinTime(2.0);
