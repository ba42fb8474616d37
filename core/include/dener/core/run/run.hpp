// A run directory: everything a training run leaves behind, kept crash-safe, and resumable.
//
//   config.toml              the effective config (run_files.hpp), loadable again
//   run.json                 versions, start time, seeds, config, the caller's note, resumes
//   metrics.csv              one row per finished episode (metrics_csv.hpp)
//   checkpoint.safetensors   every checkpoint_every episodes and at the end of train()
//   checkpoint.replay/       the replay rows of the checkpoint, appended to by each
//                            (learn/storage_log.hpp): a checkpoint writes only the new rows
//   policy.safetensors       the actors, at the end of train()
//   eval.json                evaluate()'s report (eval/report_json.hpp)
//
// Whole files are replaced atomically (atomic_file.hpp); metrics.csv is appended. train() runs
// the trainer one checkpoint interval at a time, so a checkpoint is always written between
// episodes, never from inside the trainer's callback.
//
// A stop the trainer's stop poll asks for mid-episode (learn::Trainer::set_stop_poll) ends
// train() without a checkpoint or policy: the files stay those of the newest checkpoint.
//
// create() writes config.toml, run.json and metrics.csv's header at once. open() only reads
// (the checkpoint, run.json, metrics.csv), so a caller may look at the run and drop it without
// a trace; its first train() records the resume in run.json, rewrites config.toml and cuts
// metrics.csv to the checkpoint's episodes before appending.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "dener/core/eval/evaluate.hpp"
#include "dener/core/learn/storage_log.hpp"
#include "dener/core/learn/trainer.hpp"
#include "dener/core/run/metrics_csv.hpp"
#include "dener/core/run/run_config.hpp"
#include "dener/core/run/run_files.hpp"

namespace dener::core::run {

// Where the wall time of a handle's train() calls went, in seconds summed over them (not saved:
// an opened run starts at zero). The phases do not overlap, so their sum is at most the part of
// elapsed_seconds this handle trained; the rest (writing run.json and the policy, the loop) is
// in none of them.
struct TimeProfile {
  double act = 0.0, env = 0.0, store = 0.0, update = 0.0;  // the trainer's (learn::Trainer::TimeProfile)
  double episode = 0.0;     // the trainer's episode bookkeeping and callbacks, metrics.csv's rows
                            // aside (the caller's callback is in it)
  double checkpoint = 0.0;  // every checkpoint this handle wrote
  double logging = 0.0;     // metrics.csv: appending the rows and flushing them
};

struct Info {
  int64_t episodes = 0;            // finished episodes (the trainer's count)
  int64_t start_episode = 0;       // episodes when the run was made or opened
  int64_t metrics_rows = 0;        // rows metrics.csv holds (after open: the rows it keeps)
  int64_t checkpoint_episode = -1; // episodes of checkpoint.safetensors; -1: none yet
  int32_t checkpoint_replay = -1;  // the newest checkpoint written here: 1 (with the replay
                                   // buffer, always since 0.2); -1: none written here
  bool stopped = false;            // the last train() stopped because its callback asked
  double elapsed_seconds = 0.0;    // training wall time of the run, all sessions
  double checkpoint_seconds = 0.0; // wall time of the newest checkpoint written here
  TimeProfile time;                // where this handle's training time went
};

class Run {
 public:
  // A new run in `dir` (made if it does not exist). Throws Errc::state if dir already holds a
  // run (checkpoint.safetensors), Errc::invalid_argument for a bad note (see check_note) or
  // config, Errc::io when the directory or a file cannot be made. A directory with run files
  // but no checkpoint (a run stopped before its first) is started over: its files are replaced,
  // run.json keeping the old one as "restarted_from".
  static std::unique_ptr<Run> create(const std::string& dir, const WorldConfig& world, const learn::TrainerConfig& trainer,
                                     const RunConfig& cfg, const std::string& note);

  // The run in `dir`, from its checkpoint; `cfg` null: the run config run.json records.
  // Without a checkpoint (a run stopped before its first), the run starts over from episode 0
  // with the world and trainer configs run.json records (restart). Throws Errc::io without a
  // checkpoint and a readable run.json, Errc::format for a corrupt checkpoint, a metrics.csv
  // with another header, a run.json that is not a JSON object, or one without a (valid) config
  // where it is needed.
  static std::unique_ptr<Run> open(const std::string& dir, const RunConfig* cfg, const std::string& note);

  // Trains until `until` episodes have finished (cfg's episodes when until <= 0; at most that),
  // checkpointing every checkpoint_every episodes, then writes the final checkpoint (unless the
  // newest is at the current count) and the policy. `callback` gets every finished episode,
  // with elapsed_seconds the run's; returning true stops after that step's episodes (stopped).
  void train(int64_t until, const learn::EpisodeCallback& callback);

  // Evaluates policy.safetensors in its own world and writes eval.json (the report's seconds:
  // loading and evaluating). Throws Errc::state if there is no policy yet.
  eval::Report evaluate(const eval::Options& opt, const eval::StopRequest& stop);

  const std::string& dir() const { return dir_; }
  const RunConfig& config() const { return cfg_; }
  learn::Trainer& trainer() { return *trainer_; }
  const learn::Trainer& trainer() const { return *trainer_; }
  Info info() const;
  std::string path(const char* file) const;  // dir/file

 private:
  Run(std::string dir, std::unique_ptr<learn::Trainer> trainer, const RunConfig& cfg);
  struct Pending;
  static std::unique_ptr<Run> restart(const std::string& dir, const RunConfig& rc, std::unique_ptr<Pending> pending,
                                      const std::string& note);
  Configs configs() const;
  void write_config_toml(const std::string& start_time) const;
  void begin_session();
  void train_interval(int64_t episodes, const learn::EpisodeCallback& callback);
  void save_checkpoint();

  std::string dir_;
  std::unique_ptr<learn::Trainer> trainer_;
  learn::StorageLog log_;  // the checkpoint's replay log
  RunConfig cfg_;
  MetricsCsv csv_;
  int64_t start_episode_ = 0, rows_ = 0, checkpoint_episode_ = -1;
  int32_t checkpoint_replay_ = -1;
  bool stopped_ = false;
  double elapsed_ = 0.0, checkpoint_seconds_ = 0.0;
  // This handle's totals for Info::time: every checkpoint, and metrics.csv's appends (inside the
  // trainer's episode callbacks) and flushes (after each interval).
  double checkpoint_seconds_total_ = 0.0, csv_append_seconds_ = 0.0, csv_flush_seconds_ = 0.0;

  // An opened run's session, written by its first train().
  struct Pending {
    Session session;
    std::string run_json;  // run.json as it was ("" if missing)
    std::string metrics;   // metrics.csv's kept text
  };
  std::unique_ptr<Pending> pending_;
};

}  // namespace dener::core::run
