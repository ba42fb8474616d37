// What a checkpoint costs at the paper's scale (issue 13, item 3): a full replay buffer of
// 1e6 transitions of the 10 + 1 agent, 3 obstacle world (mpe observations, state critic), and
// the 25,000 transitions of 1,000 episodes (the paper configs' checkpoint_every) stored since the
// previous checkpoint.
//   BM_CheckpointLog:        a run's checkpoint (save_checkpoint with the replay log): the
//                            networks and counters, and the new rows appended and synced.
//   BM_CheckpointSingleFile: dener_trainer_save's self-contained file, the whole buffer in it
//                            (what every run checkpoint wrote before the log).
// Storing the 25,000 rows is outside the timing. Files go to a fresh directory under $TMPDIR
// (default /tmp), removed afterwards; the single file is ~2 GB, so it runs 2 iterations.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "dener/core/config.hpp"
#include "dener/core/learn/checkpoint.hpp"
#include "dener/core/learn/maddpg/maddpg_learner.hpp"
#include "dener/core/learn/trainer.hpp"
#include "dener/core/rng.hpp"
#include "paper_setting.hpp"

namespace {

namespace fs = std::filesystem;
using dener::core::Rng;
using dener::core::WorldConfig;
using namespace dener::core::learn;

constexpr int64_t kCapacity = 1000000, kNewRows = 25000;

struct Scratch {
  fs::path dir;
  Scratch() {
    const char* t = std::getenv("TMPDIR");
    dir = fs::path(t ? t : "/tmp") / ("dener_bench_checkpoint_" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

// Rows of one world (its steps), an episode ending every 25: as training stores them.
class Filler {
 public:
  explicit Filler(maddpg::ReplayBuffer& buf) : buf_(buf), rng_(5) {
    const maddpg::ReplayShape& s = buf.shape();
    for (auto* v : {&obs_, &next_obs_}) v->resize(static_cast<size_t>(s.obs_len));
    for (auto* v : {&state_, &next_state_}) v->resize(static_cast<size_t>(s.state_len));
    act_.resize(static_cast<size_t>(s.act_len));
    rew_.resize(static_cast<size_t>(s.rew_len));
    for (auto* v : {&obs_, &state_}) draw(*v);
  }
  void add(int64_t rows) {
    for (int64_t r = 0; r < rows; ++r) {
      for (auto* v : {&act_, &rew_, &next_obs_, &next_state_}) draw(*v);
      const uint8_t done = 0, ended = ++step_ % 25 == 0;
      buf_.add_step(obs_.data(), act_.data(), rew_.data(), next_obs_.data(), state_.data(), next_state_.data(), &done,
                    &ended);
      obs_.swap(next_obs_);
      state_.swap(next_state_);
    }
  }

 private:
  void draw(std::vector<double>& v) {
    for (double& x : v) x = rng_.uniform(-1.0, 1.0);
  }
  maddpg::ReplayBuffer& buf_;
  Rng rng_;
  int64_t step_ = 0;
  std::vector<double> obs_, next_obs_, act_, rew_, state_, next_state_;
};

using dener::bench::paper_world;

TrainerConfig paper_trainer() {
  TrainerConfig c;  // defaults: 2 x 64, replay 1e6, state critic
  c.n_threads = 1;
  return c;
}

void checkpoint(benchmark::State& state, bool log_mode) {
  Scratch scratch;
  Trainer t(paper_world(), paper_trainer());
  auto& replay = dynamic_cast<maddpg::MaddpgLearner&>(t.learner()).replay();
  Filler fill(replay);
  fill.add(kCapacity);
  const std::string path = (scratch.dir / "checkpoint.safetensors").string();
  StorageLog log = checkpoint_log(path, t.config());
  if (log_mode) save_checkpoint(t, path, log);  // the log holds the full buffer
  for (auto _ : state) {
    state.PauseTiming();
    fill.add(kNewRows);
    state.ResumeTiming();
    if (log_mode) save_checkpoint(t, path, log);
    else save_checkpoint(t, path, true);
  }
  uint64_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(scratch.dir))
    if (e.is_regular_file()) bytes += e.file_size();
  state.counters["MB_on_disk"] = static_cast<double>(bytes) / 1e6;
  state.counters["buffer_rows"] = static_cast<double>(replay.size());
}

void BM_CheckpointLog(benchmark::State& state) { checkpoint(state, true); }
void BM_CheckpointSingleFile(benchmark::State& state) { checkpoint(state, false); }

}  // namespace

BENCHMARK(BM_CheckpointLog)->Iterations(5)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CheckpointSingleFile)->Iterations(2)->UseRealTime()->Unit(benchmark::kMillisecond);
