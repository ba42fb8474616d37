// `dener train`: a thin front end over the library's run directories (dener_run_*, dener.h's
// "Runs" section), which write config.toml, run.json, metrics.csv, the checkpoints, the policy
// and eval.json. This file reads the config (TOML, --set), makes or opens the run, shows the
// progress, and after training prints the evaluation table and leaves the pictures of
// evaluation episode 0 (snapshot.png, trajectory.png) in the run directory.
//
// SIGINT/SIGTERM set a flag; the episode callback then asks the run to stop at the end of the
// current step of its worlds, the library writes the final checkpoint and the policy, and the
// program exits 130 (SIGINT) or 143 (SIGTERM).
#include <nlohmann/json.hpp>

#include <chrono>
#include <cinttypes>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>

#include <sched.h>
#include <sys/utsname.h>
#include <unistd.h>

#include "capi.hpp"
#include "commands.hpp"
#include "config_file.hpp"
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
  RunPtr run;
  dener_trainer* trainer = nullptr;  // borrowed from the run
  std::string csv_warning;
};

dener_run_info run_info(const dener_run* run) {
  dener_run_info i{};
  i.struct_size = sizeof i;
  check(dener_run_info_get(run, &i), "dener_run_info_get");
  return i;
}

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

// A new run: the config file (or the defaults) with the command line, into --out or runs/.
Session create_session(const TrainOptions& opt) {
  Session s;
  s.cfg = default_config();
  if (!opt.config_path.empty()) load_config_file(opt.config_path, s.cfg);
  s.origin = opt.config_path.empty() ? "defaults" : opt.config_path;
  apply_command_line(opt, s.cfg);
  if (!opt.overrides.empty()) s.origin += " with --set";
  validate_config(s.cfg, s.origin);
  s.dir = opt.out_dir.empty() ? default_run_dir(opt.config_path) : fs::path(opt.out_dir);
  dener_run* raw = nullptr;
  const dener_status st =
      dener_run_create(s.dir.c_str(), &s.cfg.world, &s.cfg.trainer, &s.cfg.run, create_note(opt).c_str(), &raw);
  if (st == DENER_ERR_STATE)
    throw UsageError("'" + s.dir.string() + "' already holds a run: continue it with --resume, or choose another --out");
  if (st != DENER_OK) {
    const std::string msg = dener_last_error();
    if (auto named = config_error_from_library(msg, s.origin)) throw UsageError(*named);
    throw RuntimeError(msg);
  }
  s.run.reset(raw);
  check(dener_run_trainer_get(s.run.get(), &s.trainer), "dener_run_trainer_get");
  return s;
}

// The config of a resumed run: --config, else the run's config.toml; false when neither exists.
bool load_resume_config(const TrainOptions& opt, const fs::path& dir, Session& s) {
  std::error_code ec;
  s.origin = !opt.config_path.empty() ? opt.config_path : (dir / "config.toml").string();
  if (opt.config_path.empty() && !fs::exists(dir / "config.toml", ec)) return false;
  load_config_file(s.origin, s.cfg);
  return true;
}

// The run in --out, continued from its checkpoint. Its [world] and [train] configs are the
// checkpoint's; the config file may change only the run's length, checkpoints and evaluation.
Session open_session(const TrainOptions& opt) {
  if (opt.out_dir.empty()) throw UsageError("--resume needs --out DIR: the run directory to continue");
  Session s;
  s.dir = opt.out_dir;
  const fs::path ckpt = s.dir / "checkpoint.safetensors";
  std::error_code ec;
  if (!fs::exists(ckpt, ec)) throw UsageError("--resume: " + ckpt.string() + " does not exist: there is no run to continue");
  s.cfg = default_config();
  const bool from_file = load_resume_config(opt, s.dir, s);
  apply_command_line(opt, s.cfg);
  if (!from_file) s.origin = ckpt.string();
  if (!opt.overrides.empty()) s.origin += " with --set";
  validate_config(s.cfg, s.origin);
  const bool had_metrics = fs::exists(s.dir / "metrics.csv", ec);
  dener_run* raw = nullptr;
  check(dener_run_open(s.dir.c_str(), &s.cfg.run, resume_note(opt).c_str(), &raw),
        ("cannot resume from " + ckpt.string()).c_str());
  s.run.reset(raw);
  check(dener_run_trainer_get(s.run.get(), &s.trainer), "dener_run_trainer_get");
  Config saved = s.cfg;
  trainer_configs(s.trainer, saved.world, saved.trainer);
  if (!from_file) {  // the checkpoint's configs, with the command line's changes to compare
    s.cfg.world = saved.world;
    s.cfg.trainer = saved.trainer;
    apply_command_line(opt, s.cfg);
  }
  const std::string diff = first_library_difference(s.cfg, saved, "the checkpoint");
  if (!diff.empty())  // s.run is dropped: opening a run writes nothing
    throw UsageError("config: " + s.origin + ": " + diff +
                     "; a resumed run keeps its checkpoint's [world] and [train] config (only train.episodes, "
                     "train.checkpoint_every and [eval] may change)");
  const dener_run_info info = run_info(s.run.get());
  const std::string csv = (s.dir / "metrics.csv").string();
  if (!had_metrics)
    s.csv_warning = csv + " was missing: started a new one (rows of episodes before " +
                    std::to_string(info.start_episode) + " are lost)";
  else if (info.metrics_rows != info.start_episode)
    s.csv_warning = csv + " holds rows for " + std::to_string(info.metrics_rows) + " of the checkpoint's " +
                    std::to_string(info.start_episode) + " episodes";
  return s;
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
  const dener_run_info info = run_info(s.run.get());
  const dener_trainer_config& t = s.cfg.trainer;
  if (!s.csv_warning.empty()) view.message("dener: warning: " + s.csv_warning);
  std::fprintf(stderr,
               "dener train: %s\n  %s\n  config %s\n  episodes %" PRId64 " -> %" PRId64
               " (%d world%s, %d thread%s), checkpoint every %" PRId64 " episodes\n",
               s.dir.c_str(), describe_world(s.cfg.world).c_str(), s.origin.c_str(), info.start_episode,
               s.cfg.run.episodes, t.n_worlds, t.n_worlds == 1 ? "" : "s", t.n_threads, t.n_threads == 1 ? "" : "s",
               s.cfg.run.checkpoint_every);
  if (info.start_episode >= s.cfg.run.episodes)
    view.message("train: the run is at episode " + std::to_string(info.start_episode) + " of " +
                 std::to_string(s.cfg.run.episodes) + ": nothing to train");
}

struct TrainContext {
  const dener_run* run = nullptr;
  ProgressView* view = nullptr;
  int64_t noted_checkpoint = -1;  // the newest checkpoint announced
  bool warned_replay = false;
  std::exception_ptr error;
};

// A note for a checkpoint the run wrote since the last one announced (and, once, the warning
// that checkpoints no longer hold the replay buffer).
void note_checkpoint(TrainContext& c) {
  const dener_run_info info = run_info(c.run);
  if (info.checkpoint_replay < 0 || info.checkpoint_episode == c.noted_checkpoint) return;
  c.noted_checkpoint = info.checkpoint_episode;
  if (info.checkpoint_replay == 0 && !c.warned_replay) {
    c.view->message("dener: warning: the replay buffer holds more than 1 GiB: checkpoints leave it out from now on, "
                    "so a resumed run refills it and is no longer bit-identical to an uninterrupted one");
    c.warned_replay = true;
  }
  c.view->note("train: checkpoint at episode " + std::to_string(info.checkpoint_episode) + " (" +
               fmt("%.1f", info.checkpoint_seconds) + " s" + (info.checkpoint_replay ? "" : ", without replay") + ")");
}

// Called by dener_run_train after every finished episode (its row is in metrics.csv already).
int32_t on_episode(const dener_episode_metrics* m, void* user) noexcept {
  auto* c = static_cast<TrainContext*>(user);
  try {
    note_checkpoint(*c);
    c->view->episode(*m, m->elapsed_seconds);
  } catch (...) {
    c->error = std::current_exception();  // nothing may unwind through the library
    return 1;
  }
  return g_signal != 0 ? 1 : 0;
}

// Trains to the run's total, then prints the summary line.
void train_run(Session& s, ProgressView& view) {
  TrainContext ctx;
  ctx.run = s.run.get();
  ctx.view = &view;
  ctx.noted_checkpoint = run_info(s.run.get()).checkpoint_episode;
  const Progress p0 = trainer_progress(s.trainer);
  const auto t0 = Clock::now();
  const dener_status st = dener_run_train(s.run.get(), 0, on_episode, &ctx);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (ctx.error) std::rethrow_exception(ctx.error);
  check(st, "dener_run_train");
  view.finish();
  note_checkpoint(ctx);
  const Progress p1 = trainer_progress(s.trainer);
  std::printf("dener train: %s: episodes %" PRId64 " -> %" PRId64 " in %s (%.1f episodes/s), %" PRId64
              " env steps, %" PRId64 " update rounds\n",
              s.dir.c_str(), p0.episodes, p1.episodes, duration_text(seconds).c_str(),
              seconds > 0 ? static_cast<double>(p1.episodes - p0.episodes) / seconds : 0.0, p1.env_steps,
              p1.update_rounds);
  std::fflush(stdout);
}

// ---------------------------------------------------------------------------------------------
// After training

int report_interrupt(const Session& s, ProgressView& view) {
  const int sig = g_signal;
  view.message(std::string("dener: interrupted by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") + " at episode " +
               std::to_string(run_info(s.run.get()).episodes) + ": wrote " +
               (s.dir / "checkpoint.safetensors").string() + " and " + (s.dir / "policy.safetensors").string() +
               "; continue with: dener train --resume --out " + s.dir.string());
  return 128 + sig;
}

int32_t poll_signal(int64_t, int64_t, void*) noexcept { return g_signal != 0 ? 1 : 0; }

// The run's evaluation (eval.json by the library), its table, and the pictures of episode 0.
int evaluate_run(const Session& s, ProgressView& view) {
  EvalReport r;
  r.policy_path = (s.dir / "policy.safetensors").string();
  r.world = s.cfg.world;
  r.summary.struct_size = sizeof r.summary;
  const dener_status st = dener_run_evaluate(s.run.get(), nullptr, &r.summary, poll_signal, nullptr);
  if (st == DENER_ERR_STATE && g_signal != 0) {
    view.message("dener: evaluation interrupted; the run is complete, evaluate it with: dener eval " + s.dir.string());
    return 128 + g_signal;
  }
  check(st, "dener_run_evaluate");
  std::printf("\n");
  print_eval_table(std::cout, r);
  std::cout << "\nwrote " << (s.dir / "eval.json").string() << "\n" << std::flush;
  leave_episode_images(r.policy_path, s.cfg.run.eval_seed, s.dir.string());
  return 0;
}

}  // namespace

int run_train(const TrainOptions& opt) {
  Session s = opt.resume ? open_session(opt) : create_session(opt);
  const dener_run_info info = run_info(s.run.get());
  ProgressView view(isatty(fileno(stderr)) != 0, info.start_episode, s.cfg.run.episodes, info.elapsed_seconds);
  print_header(s, view);
  const SignalGuard signals;
  train_run(s, view);
  if (g_signal != 0) return report_interrupt(s, view);
  return s.cfg.run.eval_episodes > 0 ? evaluate_run(s, view) : 0;
}

}  // namespace dener_cli
