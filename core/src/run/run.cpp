// Making and opening run directories, and the files each session writes (run.hpp).
#include "dener/core/run/run.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>

#include "../regular_file.hpp"
#include "dener/core/atomic_file.hpp"
#include "dener/core/error.hpp"
#include "dener/core/learn/checkpoint.hpp"
#include "dener/core/version.hpp"

namespace dener::core::run {
namespace fs = std::filesystem;

namespace {

void require_dir_name(const std::string& dir) {
  if (dir.empty()) invalid("dir is empty");
}

bool file_exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

// run.json is a few kB per session; anything near this is not a run's record.
constexpr uint64_t kMaxRunJsonBytes = uint64_t{64} << 20;

// The text of run.json, or "" if it does not exist. A FIFO, a directory or a device in its place
// is refused (Errc::io) rather than opened: a FIFO would block Run::open forever.
std::string read_text(const fs::path& p) {
  if (!file_exists(p)) return "";
  return read_regular_file(p.string(), kMaxRunJsonBytes);
}

// Refuses a path that is a file, and a directory that already holds a run: one with a
// checkpoint. A directory whose run stopped before its first checkpoint (run files, no
// checkpoint) holds nothing to continue from, so a new run may start over in it.
void require_no_run(const std::string& dir) {
  const fs::path d(dir);
  std::error_code ec;
  if (fs::exists(d, ec) && !fs::is_directory(d, ec)) fail(Errc::io, "dir: '" + dir + "' exists and is not a directory");
  if (file_exists(d / "checkpoint.safetensors"))
    fail(Errc::state, "dir: '" + dir +
                          "' already holds a run (it has checkpoint.safetensors): continue it with dener_run_open, "
                          "or choose another directory");
}

}  // namespace

Run::Run(std::string dir, std::unique_ptr<learn::Trainer> trainer, const RunConfig& cfg)
    : dir_(std::move(dir)),
      trainer_(std::move(trainer)),
      log_(learn::checkpoint_log(path("checkpoint.safetensors"), trainer_->config())),
      cfg_(cfg) {}

std::unique_ptr<Run> Run::create(const std::string& dir, const WorldConfig& world, const learn::TrainerConfig& trainer,
                                 const RunConfig& cfg, const std::string& note) {
  require_dir_name(dir);
  validate(world);
  learn::validate(trainer);
  validate(cfg);
  check_note(note, kRunJsonKeys, "note_json");
  require_no_run(dir);
  remove_stale_temp_files(dir);  // of an earlier run killed before its first checkpoint
  std::unique_ptr<Run> r(new Run(dir, std::make_unique<learn::Trainer>(world, trainer), cfg));
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) fail(Errc::io, "cannot create the run directory '" + dir + "': " + ec.message());
  // A directory holds a run to continue once it has a checkpoint (require_no_run, open).
  const Session s{dir, utc_now(), 0, note};
  // A run that stopped before its first checkpoint is replaced; its run.json's history stays
  // in the new one ("restarted_from").
  const std::string previous = read_text(fs::path(dir) / "run.json");
  r->write_config_toml(s.start_time);
  write_file_atomic(r->path("run.json"), new_run_json(s, r->configs(), previous));
  r->csv_.start(r->path("metrics.csv"), MetricsCsv::header() + "\n");
  return r;
}

std::unique_ptr<Run> Run::open(const std::string& dir, const RunConfig* cfg, const std::string& note) {
  require_dir_name(dir);
  if (cfg) validate(*cfg);
  check_note(note, kResumeKeys, "note_json");
  const fs::path d(dir);
  const std::string ckpt = (d / "checkpoint.safetensors").string();
  auto pending = std::make_unique<Pending>();
  pending->run_json = read_text(d / "run.json");
  const bool has_checkpoint = file_exists(ckpt);
  if (!has_checkpoint && pending->run_json.empty())
    fail(Errc::io, "dir: '" + ckpt + "' does not exist and there is no readable run.json: there is no run to continue");
  if (!cfg && pending->run_json.empty())
    fail(Errc::io, "dir: '" + (d / "run.json").string() + "' is missing or unreadable: pass the run config");
  // A run.json that is there but not a run's record is refused rather than silently replaced:
  // it holds the run's history (sessions, notes), which a new file would lose.
  if (file_exists(d / "run.json")) check_run_json(pending->run_json, (d / "run.json").string());
  const RunConfig rc = cfg ? *cfg : run_config_from_run_json(pending->run_json, (d / "run.json").string());
  if (!has_checkpoint) return restart(dir, rc, std::move(pending), note);
  learn::StorageLog log = learn::checkpoint_log(ckpt, learn::TrainerConfig{});
  std::unique_ptr<Run> r(new Run(dir, learn::load_checkpoint(ckpt, learn::make_learner, &log), rc));
  r->log_ = std::move(log);  // the next checkpoint appends to the log this one committed
  const MetricsCsv::Kept kept = MetricsCsv::read_kept(r->path("metrics.csv"), r->trainer_->episodes());
  r->start_episode_ = r->checkpoint_episode_ = r->trainer_->episodes();
  r->rows_ = kept.rows;
  r->elapsed_ = kept.elapsed;
  pending->metrics = kept.text;
  pending->session = Session{dir, utc_now(), r->start_episode_, note};
  r->pending_ = std::move(pending);
  return r;
}

// A run stopped before its first checkpoint (killed, or its disk full, while writing it; or
// stopped mid-episode before it): it starts over from episode 0 with the world and trainer
// configs its run.json records, so it trains as a new run of that seed would. Its first train()
// restarts metrics.csv and records the session as a resume from episode 0.
std::unique_ptr<Run> Run::restart(const std::string& dir, const RunConfig& rc, std::unique_ptr<Pending> pending,
                                  const std::string& note) {
  const std::string source = (fs::path(dir) / "run.json").string();
  const Configs recorded = configs_from_run_json(pending->run_json, source);
  std::unique_ptr<Run> r(new Run(dir, std::make_unique<learn::Trainer>(recorded.world, recorded.trainer), rc));
  pending->metrics = MetricsCsv::header() + "\n";
  pending->session = Session{dir, utc_now(), 0, note};
  r->pending_ = std::move(pending);
  return r;
}

void Run::begin_session() {
  if (!pending_) return;
  // The session starts writing here (open only reads): temp files of writes that an earlier
  // session's kill interrupted go first, or they would stay forever.
  remove_stale_temp_files(dir_);
  log_.collect();
  write_config_toml(pending_->session.start_time);
  write_file_atomic(path("run.json"), resumed_run_json(pending_->run_json, pending_->session, configs()));
  csv_.start(path("metrics.csv"), pending_->metrics);
  pending_.reset();
}

void Run::write_config_toml(const std::string& start_time) const {
  const std::vector<std::string> comment = {
      "The effective config of the run in " + dir_ + " (written by dener " + kVersion + ", " + start_time + ").",
      "Every key is listed; `dener train --resume --out " + dir_ + "` reads this file again."};
  write_file_atomic(path("config.toml"), config_toml(configs(), comment));
}

Configs Run::configs() const { return Configs{trainer_->world_config(), trainer_->config(), cfg_}; }

std::string Run::path(const char* file) const { return (fs::path(dir_) / file).string(); }

Info Run::info() const {
  Info i;
  i.episodes = trainer_->episodes();
  i.start_episode = start_episode_;
  i.metrics_rows = rows_;
  i.checkpoint_episode = checkpoint_episode_;
  i.checkpoint_replay = checkpoint_replay_;
  i.stopped = stopped_;
  i.elapsed_seconds = elapsed_;
  i.checkpoint_seconds = checkpoint_seconds_;
  const learn::Trainer::TimeProfile& t = trainer_->time_profile();
  i.time.act = t.act;
  i.time.env = t.env;
  i.time.store = t.store;
  i.time.update = t.update;
  // The appends ran inside the trainer's episode callbacks: counted once, as logging (the max
  // only absorbs rounding).
  i.time.episode = std::max(t.episode - csv_append_seconds_, 0.0);
  i.time.checkpoint = checkpoint_seconds_total_;
  i.time.logging = csv_append_seconds_ + csv_flush_seconds_;
  return i;
}

}  // namespace dener::core::run
