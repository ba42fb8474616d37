// `dener train`: a thin front end over the library's run directories (dener_run_*, dener.h's
// "Runs" section), which write config.toml, run.json, metrics.csv, the checkpoints, the policy
// and eval.json. This file reads the config (TOML, --set), makes or opens the run, shows the
// progress, and after training prints where the time went (the library's phases), the
// evaluation table, and leaves the pictures of evaluation episode 0 (snapshot.png,
// trajectory.png) in the run directory.
//
// SIGINT/SIGTERM set a flag, which the trainer's stop callback (dener_trainer_stop_callback_set)
// hands to the library between vector steps and update rounds, so training stops within about
// a second however long an episode is: at the episode boundary if it is that near (then the
// library writes the final checkpoint and the policy), else at once, mid-episode, leaving the
// newest checkpoint as it is (the partial episode and those after that checkpoint are trained
// again by --resume). The program exits 130 (SIGINT) or 143 (SIGTERM). A second signal, while
// the final checkpoint is written, ends the program at once (SA_RESETHAND): the checkpoint is
// written atomically, so the previous one stays whole (the next session removes the temp file).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <string>
#include <thread>
#include <utility>

#include <sched.h>
#include <sys/utsname.h>
#include <unistd.h>

#include "commands.hpp"
#include "config_file.hpp"
#include "errors.hpp"
#include "evaluate.hpp"
#include "progress_view.hpp"
#include "render_episode.hpp"
#include "signals.hpp"

namespace dener_cli {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// ---------------------------------------------------------------------------------------------
// What run.json gets from the CLI (dener_run_create's and dener_run_open's note)

nlohmann::ordered_json machine_json() {
  nlohmann::ordered_json m;
  char host[256] = {};
  m["hostname"] = gethostname(host, sizeof host - 1) == 0 ? std::string(host) : std::string("?");
  // nproc: the CPUs this process may run on (as nproc(1) reports), and those online.
  int64_t usable = static_cast<int64_t>(std::thread::hardware_concurrency());
#if defined(__linux__)
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) usable = CPU_COUNT(&set);
#endif
  m["nproc"] = usable;
  m["cpus_online"] = static_cast<int64_t>(sysconf(_SC_NPROCESSORS_ONLN));
  struct utsname u {};
  if (uname(&u) == 0) m["os"] = std::string(u.sysname) + " " + u.release + " " + u.machine;
#if defined(__clang__)
  m["compiler"] = std::string("Clang ") + __clang_version__;
#elif defined(__GNUC__)
  m["compiler"] = std::string("GCC ") + __VERSION__;
#endif
  return m;
}

std::string create_note(const TrainOptions& opt) {
  nlohmann::ordered_json n;
  n["command"] = "train";
  n["argv"] = opt.argv;
  n["header_version"] = DENER_VERSION;
  n["header_abi_version"] = DENER_ABI_VERSION;
  n["config_file"] = opt.config_path.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(opt.config_path);
  n["overrides"] = opt.overrides;
  n["machine"] = machine_json();
  return n.dump();
}

std::string resume_note(const TrainOptions& opt) {
  return nlohmann::ordered_json{{"argv", opt.argv}, {"machine", machine_json()}}.dump();
}

// ---------------------------------------------------------------------------------------------
// The session: the config and the run it trains

struct Session {
  Config cfg;
  std::string origin;  // where the config came from, for messages
  fs::path dir;
  dener::Run run;
  std::string csv_warning;
};

// --set and --episodes over cfg.
void apply_command_line(const TrainOptions& opt, Config& cfg) {
  for (const std::string& s : opt.overrides) apply_override(s, cfg);
  if (opt.episodes) cfg.run.episodes = *opt.episodes;
}

fs::path default_run_dir(const std::string& config_path) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  const std::string stem = config_path.empty() ? "default" : fs::path(config_path).stem().string();
  const fs::path base = fs::path("runs") / (stem + "-" + stamp);
  fs::path p = base;
  std::error_code ec;
  for (int i = 2; fs::exists(p, ec); ++i) p = base.string() + "-" + std::to_string(i);
  return p;
}

// The run of a new session in dir. A directory that holds a run already, and a config the
// library rejects, are usage errors.
dener::Run create_run(const TrainOptions& opt, const fs::path& dir, const Config& cfg, const std::string& origin) {
  try {
    return dener::Run::create(dir, dener::WorldConfig(cfg.world), dener::TrainerConfig(cfg.trainer),
                              dener::RunConfig(cfg.run), create_note(opt));
  } catch (const dener::Error& e) {
    if (e.status() == DENER_ERR_STATE)
      throw UsageError("'" + dir.string() +
                       "' already holds a run: continue it with --resume, or choose another --out");
    if (auto named = config_error_from_library(e.what(), origin)) throw UsageError(*named);
    throw;
  }
}

// A new run: the config file (or the defaults) with the command line, into --out or runs/.
Session create_session(const TrainOptions& opt) {
  Config cfg = default_config();
  if (!opt.config_path.empty()) load_config_file(opt.config_path, cfg);
  std::string origin = opt.config_path.empty() ? "defaults" : opt.config_path;
  apply_command_line(opt, cfg);
  if (!opt.overrides.empty()) origin += " with --set";
  validate_config(cfg, origin);
  fs::path dir = opt.out_dir.empty() ? default_run_dir(opt.config_path) : fs::path(opt.out_dir);
  std::error_code ec;
  if (!fs::exists(dir / "checkpoint.safetensors", ec) &&
      (fs::exists(dir / "metrics.csv", ec) || fs::exists(dir / "run.json", ec)))
    std::fprintf(stderr,
                 "dener train: %s holds a run that stopped before its first checkpoint: starting a new run there "
                 "(run.json keeps the old record as \"restarted_from\")\n",
                 dir.c_str());
  dener::Run run = create_run(opt, dir, cfg, origin);
  return Session{std::move(cfg), std::move(origin), std::move(dir), std::move(run), {}};
}

// The config of a resumed run: --config, else the run's config.toml; false when neither exists.
bool load_resume_config(const TrainOptions& opt, const fs::path& dir, Config& cfg, std::string& origin) {
  std::error_code ec;
  origin = !opt.config_path.empty() ? opt.config_path : (dir / "config.toml").string();
  if (opt.config_path.empty() && !fs::exists(dir / "config.toml", ec)) return false;
  load_config_file(origin, cfg);
  return true;
}

// A resumed run keeps its checkpoint's [world] and [train] configs: a config that changes one is
// a usage error. Without a config file, cfg takes the checkpoint's, with the command line's
// changes (which are then what is compared).
void check_resume_config(const TrainOptions& opt, const dener::Run& run, bool from_file, Config& cfg,
                         const std::string& origin) {
  const dener::TrainerView trainer = run.trainer();
  Config saved = cfg;
  saved.world = trainer.world_config().c();
  saved.trainer = trainer.config().c();
  if (!from_file) {
    cfg.world = saved.world;
    cfg.trainer = saved.trainer;
    apply_command_line(opt, cfg);
  }
  const std::string diff = first_library_difference(cfg, saved, "the checkpoint");
  if (!diff.empty())  // the run is dropped: opening a run writes nothing
    throw UsageError("config: " + origin + ": " + diff +
                     "; a resumed run keeps its checkpoint's [world] and [train] config (only train.episodes, "
                     "train.checkpoint_every and [eval] may change)");
}

// What a resumed run's metrics.csv lacks, as a warning ("" when it is whole).
std::string metrics_warning(const fs::path& dir, bool had_metrics, const dener_run_info& info) {
  const std::string csv = (dir / "metrics.csv").string();
  if (!had_metrics)
    return csv + " was missing: started a new one (rows of episodes before " + std::to_string(info.start_episode) +
           " are lost)";
  if (info.metrics_rows != info.start_episode)
    return csv + " holds rows for " + std::to_string(info.metrics_rows) + " of the checkpoint's " +
           std::to_string(info.start_episode) + " episodes";
  return {};
}

// The run in --out, continued from its checkpoint. Its [world] and [train] configs are the
// checkpoint's; the config file may change only the run's length, checkpoints and evaluation.
Session open_session(const TrainOptions& opt) {
  if (opt.out_dir.empty()) throw UsageError("--resume needs --out DIR: the run directory to continue");
  fs::path dir = opt.out_dir;
  const fs::path ckpt = dir / "checkpoint.safetensors";
  std::error_code ec;
  // Without a checkpoint, a run.json means a run stopped before its first one: the library
  // starts it over from episode 0 with the configs run.json records.
  const bool has_checkpoint = fs::exists(ckpt, ec);
  if (!has_checkpoint && !fs::exists(dir / "run.json", ec))
    throw UsageError("--resume: " + ckpt.string() + " does not exist: there is no run to continue");
  if (!has_checkpoint)
    std::fprintf(stderr,
                 "dener train: %s has no checkpoint (the run stopped before its first): starting it over from "
                 "episode 0 with its recorded config\n",
                 dir.c_str());
  Config cfg = default_config();
  std::string origin;
  const bool from_file = load_resume_config(opt, dir, cfg, origin);
  apply_command_line(opt, cfg);
  if (!from_file) origin = has_checkpoint ? ckpt.string() : (dir / "run.json").string();
  if (!opt.overrides.empty()) origin += " with --set";
  validate_config(cfg, origin);
  const bool had_metrics = fs::exists(dir / "metrics.csv", ec);
  const dener::RunConfig run_cfg(cfg.run);
  dener::Run run = with_context("cannot resume from " + (has_checkpoint ? ckpt : dir).string(),
                                [&] { return dener::Run::open(dir, &run_cfg, resume_note(opt)); });
  check_resume_config(opt, run, from_file, cfg, origin);
  std::string warning = has_checkpoint ? metrics_warning(dir, had_metrics, run.info()) : std::string();
  return Session{std::move(cfg), std::move(origin), std::move(dir), std::move(run), std::move(warning)};
}

// ---------------------------------------------------------------------------------------------
// Training

std::string describe_world(const dener_world_config& w) {
  std::string proto = world_enum_name("protocol", w.protocol);
  if (w.protocol == DENER_PROTOCOL_KNN) proto += " (k = " + std::to_string(w.knn_k) + ")";
  if (w.protocol == DENER_PROTOCOL_CR) proto += " (d_cr = " + fmt("%g", w.d_cr) + " m)";
  const std::string side = fmt("%g", 2 * w.arena_half_size);
  return std::to_string(w.n_pursuers) + " pursuers, " + std::to_string(w.n_evaders) +
         (w.n_evaders == 1 ? " evader, " : " evaders, ") + std::to_string(w.n_obstacles) + " obstacles; arena " +
         side + " m x " + side + " m; " + std::to_string(w.episode_length) + " steps per episode; protocol " + proto;
}

void print_header(const Session& s, ProgressView& view) {
  const dener_run_info info = s.run.info();
  const dener_trainer_config& t = s.cfg.trainer;
  if (!s.csv_warning.empty()) view.message("dener: warning: " + s.csv_warning);
  // n_threads = 0 is one per core, as the library's thread pool counts them.
  const int32_t threads =
      t.n_threads > 0 ? t.n_threads : static_cast<int32_t>(std::max(1u, std::thread::hardware_concurrency()));
  std::fprintf(stderr,
               "dener train: %s\n  %s\n  config %s\n  episodes %" PRId64 " -> %" PRId64
               " (%d world%s, %d thread%s), checkpoint every %" PRId64 " episodes\n",
               s.dir.c_str(), describe_world(s.cfg.world).c_str(), s.origin.c_str(), info.start_episode,
               s.cfg.run.episodes, t.n_worlds, t.n_worlds == 1 ? "" : "s", threads, threads == 1 ? "" : "s",
               s.cfg.run.checkpoint_every);
  if (info.start_episode >= s.cfg.run.episodes)
    view.message("train: the run is at episode " + std::to_string(info.start_episode) + " of " +
                 std::to_string(s.cfg.run.episodes) + ": nothing to train");
}

// The checkpoints announced while training.
struct CheckpointNotes {
  const dener::Run* run = nullptr;
  ProgressView* view = nullptr;
  int64_t noted_checkpoint = -1;  // the newest checkpoint announced
};

// A note for a checkpoint the run wrote since the last one announced.
void note_checkpoint(CheckpointNotes& c) {
  const dener_run_info info = c.run->info();
  if (info.checkpoint_replay < 0 || info.checkpoint_episode == c.noted_checkpoint) return;
  c.noted_checkpoint = info.checkpoint_episode;
  c.view->note("train: checkpoint at episode " + std::to_string(info.checkpoint_episode) + " (" +
               fmt("%.1f", info.checkpoint_seconds) + " s)");
}

extern "C" int32_t dener_cli_stop_requested(void*) { return g_signal != 0 ? 1 : 0; }

// "where the time went": the library's phases of this session's training (dener_run_info's
// time_*_seconds, after minus before), largest first, and the rest of `seconds` (the wall time
// of the dener_run_train call: run.json, the policy, the loop) as "other".
void print_time_profile(const dener_run_info& before, const dener_run_info& after, double seconds) {
  struct Phase {
    const char* name;
    double seconds;
  };
  Phase phases[] = {
      {"acting", after.time_act_seconds - before.time_act_seconds},
      {"environment", after.time_env_seconds - before.time_env_seconds},
      {"storing", after.time_store_seconds - before.time_store_seconds},
      {"update rounds", after.time_update_seconds - before.time_update_seconds},
      {"episode bookkeeping", after.time_episode_seconds - before.time_episode_seconds},
      {"metrics logging", after.time_logging_seconds - before.time_logging_seconds},
      {"checkpoints", after.time_checkpoint_seconds - before.time_checkpoint_seconds},
  };
  std::stable_sort(std::begin(phases), std::end(phases),
                   [](const Phase& a, const Phase& b) { return a.seconds > b.seconds; });
  double accounted = 0.0;
  for (const Phase& p : phases) accounted += p.seconds;
  const auto line = [&](const char* name, double s) {
    std::printf("  %-20s %9.2f s %6.1f%%\n", name, s, 100.0 * s / seconds);
  };
  std::printf("where the time went (%.2f s of training):\n", seconds);
  for (const Phase& p : phases) line(p.name, p.seconds);
  line("other", std::max(seconds - accounted, 0.0));
}

// Trains to the run's total, then prints the summary line. After every finished episode (its
// row is in metrics.csv already) the progress and any new checkpoint are shown; a signal asks
// the run to stop, through the trainer's stop callback (within about a second).
void train_run(Session& s, ProgressView& view) {
  const dener_run_info info0 = s.run.info();
  CheckpointNotes notes{&s.run, &view, info0.checkpoint_episode};
  const dener::TrainerProgress p0 = s.run.trainer().progress();
  dener::check(dener_trainer_stop_callback_set(s.run.trainer().get(), dener_cli_stop_requested, nullptr));
  const auto t0 = Clock::now();
  s.run.train(0, [&](const dener_episode_metrics& m) {
    note_checkpoint(notes);
    view.episode(m, m.elapsed_seconds);
    return g_signal != 0 ? dener::TrainControl::stop : dener::TrainControl::proceed;
  });
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  view.finish();
  note_checkpoint(notes);
  const dener::TrainerProgress p1 = s.run.trainer().progress();
  std::printf("dener train: %s: episodes %" PRId64 " -> %" PRId64 " in %s (%.1f episodes/s), %" PRId64
              " env steps, %" PRId64 " update rounds\n",
              s.dir.c_str(), p0.episodes, p1.episodes, duration_text(seconds).c_str(),
              seconds > 0 ? static_cast<double>(p1.episodes - p0.episodes) / seconds : 0.0, p1.env_steps,
              p1.update_rounds);
  // Also after a signal (the run stopped early); not when there was nothing to train.
  if (p1.env_steps > p0.env_steps && seconds > 0) print_time_profile(info0, s.run.info(), seconds);
  std::fflush(stdout);
}

// ---------------------------------------------------------------------------------------------
// After training

int report_interrupt(const Session& s, ProgressView& view) {
  const int sig = g_signal;
  const dener_run_info info = s.run.info();
  const dener::TrainerProgress p = s.run.trainer().progress();
  const std::string by = std::string("dener: interrupted by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM");
  const std::string resume = "; continue with: dener train --resume --out " + s.dir.string();
  // Stopped mid-episode (dener_trainer_stop_callback_set): steps of unfinished episodes.
  const bool mid_episode = p.env_steps != p.episodes * static_cast<int64_t>(s.cfg.world.episode_length);
  if (!mid_episode) {
    view.message(by + " at episode " + std::to_string(info.episodes) + ": wrote " +
                 (s.dir / "checkpoint.safetensors").string() + " and " + (s.dir / "policy.safetensors").string() + resume);
  } else {  // stopped mid-episode: the library wrote nothing
    const std::string kept = info.checkpoint_episode < 0
                                 ? std::string("there is no checkpoint yet: the run starts over from episode 0")
                                 : "the checkpoint at episode " + std::to_string(info.checkpoint_episode) +
                                       " is the run's last consistent state (the episodes after it are trained again)";
    view.message(by + " during episode " + std::to_string(info.episodes) + ": the partial episode is not saved; " +
                 kept + resume);
  }
  return 128 + sig;
}

// The run's evaluation (eval.json by the library), its table, and the pictures of episode 0.
// A signal stops it before the next episode.
int evaluate_run(Session& s, ProgressView& view) {
  EvalReport r;
  r.policy_path = (s.dir / "policy.safetensors").string();
  r.world = dener::WorldConfig(s.cfg.world);
  try {
    r.result.summary = s.run.evaluate(nullptr, [](int64_t, int64_t) {
      return g_signal != 0 ? dener::EvalControl::stop : dener::EvalControl::proceed;
    });
  } catch (const dener::Error& e) {
    if (e.status() != DENER_ERR_STATE || g_signal == 0) throw;
    view.message("dener: evaluation interrupted; the run is complete, evaluate it with: dener eval " + s.dir.string());
    return 128 + g_signal;
  }
  std::printf("\n");
  print_eval_table(std::cout, r);
  std::cout << "\nwrote " << (s.dir / "eval.json").string() << "\n" << std::flush;
  leave_episode_images(r.policy_path, s.cfg.run.eval_seed, s.dir.string());
  return 0;
}

}  // namespace

int run_train(const TrainOptions& opt) {
  Session s = opt.resume ? open_session(opt) : create_session(opt);
  const dener_run_info info = s.run.info();
  ProgressView view(isatty(fileno(stderr)) != 0, info.start_episode, s.cfg.run.episodes, info.elapsed_seconds);
  print_header(s, view);
  const SignalGuard signals;
  train_run(s, view);
  if (g_signal != 0) return report_interrupt(s, view);
  return s.cfg.run.eval_episodes > 0 ? evaluate_run(s, view) : 0;
}

}  // namespace dener_cli
