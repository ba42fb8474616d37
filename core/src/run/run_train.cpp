// Training a run one checkpoint interval at a time, its checkpoints, and its evaluation.
#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>

#include "dener/core/atomic_file.hpp"
#include "dener/core/error.hpp"
#include "dener/core/eval/report_json.hpp"
#include "dener/core/learn/checkpoint.hpp"
#include "dener/core/learn/policy.hpp"
#include "dener/core/run/run.hpp"

namespace dener::core::run {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

void Run::train(int64_t until, const learn::EpisodeCallback& callback) {
  const int64_t target = until > 0 ? until : cfg_.episodes;
  if (target > cfg_.episodes)
    invalid("until = " + std::to_string(until) + " is past the run config's episodes = " + std::to_string(cfg_.episodes));
  begin_session();
  stopped_ = false;
  const int64_t every = cfg_.checkpoint_every;
  while (trainer_->episodes() < target && !stopped_) {
    const int64_t done = trainer_->episodes();
    int64_t chunk = target - done;
    if (every > 0) chunk = std::min(chunk, every - done % every);
    train_interval(chunk, callback);
    if (trainer_->stopped_by_poll()) stopped_ = true;
    if (trainer_->episodes() < target && !stopped_) save_checkpoint();
  }
  // Stopped mid-episode (the trainer's stop poll): no checkpoint can hold that state, so the
  // files stay those of the newest checkpoint, the last consistent state (open() continues from
  // it and trains the episodes after it again, to the same results). The handle itself may
  // train on: its trainer continues the episode where it paused.
  if (trainer_->mid_episode()) return;
  if (checkpoint_episode_ != trainer_->episodes()) save_checkpoint();
  learn::export_policy(*trainer_, path("policy.safetensors"));
}

// One dener trainer call: every finished episode becomes a row of metrics.csv (with the run's
// elapsed time) before the caller's callback sees it.
void Run::train_interval(int64_t episodes, const learn::EpisodeCallback& callback) {
  const Clock::time_point t0 = Clock::now();
  const double base = elapsed_;
  std::exception_ptr error;
  const learn::EpisodeCallback on_episode = [&](const learn::EpisodeMetrics& m) {
    try {
      learn::EpisodeMetrics row = m;
      const Clock::time_point a0 = Clock::now();
      row.elapsed_seconds = base + std::chrono::duration<double>(a0 - t0).count();
      csv_.append(row);
      csv_append_seconds_ += seconds_since(a0);
      ++rows_;
      if (callback && callback(row)) stopped_ = true;
    } catch (...) {
      // Stop at the end of the step (the trainer stays consistent), then throw.
      error = std::current_exception();
      return true;
    }
    return stopped_;
  };
  trainer_->train(episodes, on_episode);
  elapsed_ = base + seconds_since(t0);
  if (error) std::rethrow_exception(error);
  // Rows reach the file before the checkpoint that counts them. The flush is training time
  // too: elapsed counts it, so the phases of Info::time stay within elapsed.
  const Clock::time_point f0 = Clock::now();
  csv_.flush();
  const double flush = seconds_since(f0);
  csv_flush_seconds_ += flush;
  elapsed_ += flush;
}

void Run::save_checkpoint() {
  const Clock::time_point t0 = Clock::now();
  // Only the rows stored since the previous checkpoint are written (to the replay log).
  learn::save_checkpoint(*trainer_, path("checkpoint.safetensors"), log_);
  checkpoint_seconds_ = seconds_since(t0);
  checkpoint_seconds_total_ += checkpoint_seconds_;
  elapsed_ += checkpoint_seconds_;
  checkpoint_episode_ = trainer_->episodes();
  checkpoint_replay_ = 1;
}

eval::Report Run::evaluate(const eval::Options& opt, const eval::StopRequest& stop) {
  const std::string policy_path = path("policy.safetensors");
  std::error_code ec;
  if (!std::filesystem::exists(policy_path, ec))
    fail(Errc::state, "'" + policy_path + "' does not exist: train the run first (its end writes the policy)");
  const Clock::time_point t0 = Clock::now();
  learn::Policy policy = learn::Policy::load(policy_path);
  eval::Report r = eval::evaluate(policy, opt, stop);
  r.seconds = seconds_since(t0);
  write_file_atomic(path("eval.json"), eval::report_json(r, policy.world_config(), policy_path));
  return r;
}

}  // namespace dener::core::run
