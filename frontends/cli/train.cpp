// `dener train`: MADDPG through the C ABI's trainer, with a run directory that holds everything
// a run leaves behind:
//   config.toml              the effective config (the file after --set), loadable again
//   run.json                 config, seeds, versions, machine, start time (and resumes)
//   metrics.csv              one row per finished episode (dener_episode_metrics)
//   checkpoint.safetensors   every checkpoint_every episodes and at the end (dener_trainer_save)
//   policy.safetensors       the actors at the end (dener_trainer_export_policy)
//   eval.json                the evaluation after training (as `dener eval` writes it)
//   snapshot.png             the final state of evaluation episode 0 (network edges drawn)
//   trajectory.png           every agent's path in evaluation episode 0
//
// Training runs as a sequence of dener_trainer_train calls, one per checkpoint interval, so a
// checkpoint is always written between episodes (never from inside the callback, where the
// trainer is in the middle of finishing a batch of worlds). SIGINT/SIGTERM set a flag; the
// callback then asks the trainer to stop at the end of the current batch of worlds, the final
// checkpoint and policy are written and the program exits 130 (SIGINT) or 143 (SIGTERM).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cinttypes>
#include <climits>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <deque>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <sched.h>
#include <sys/utsname.h>
#include <unistd.h>

#include "capi.hpp"
#include "commands.hpp"
#include "config_file.hpp"
#include "evaluate.hpp"
#include "render_episode.hpp"
#include "signals.hpp"

namespace dener_cli {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// ---------------------------------------------------------------------------------------------
// Small helpers

std::string utc_time(std::chrono::system_clock::time_point t, const char* format) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string duration_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds < 10.0) return fmt("%.1fs", seconds);
  const auto s = static_cast<int64_t>(seconds + 0.5);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%" PRId64 "h%02" PRId64 "m", s / 3600, (s / 60) % 60);
  else if (s >= 60)
    std::snprintf(buf, sizeof buf, "%" PRId64 "m%02" PRId64 "s", s / 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%" PRId64 "s", s);
  return buf;
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw RuntimeError("cannot read '" + p.string() + "'");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

nlohmann::ordered_json section_json(const Config& cfg, std::string_view section) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for_each_field(cfg, section, [&](std::string_view key, const FieldValue& v, bool) {
    std::visit([&](const auto& x) { j[std::string(key)] = x; }, v);
  });
  return j;
}

nlohmann::ordered_json config_json(const Config& cfg) {
  return {{"world", section_json(cfg, "world")}, {"train", section_json(cfg, "train")}, {"eval", section_json(cfg, "eval")}};
}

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
  if (uname(&u) == 0)
    m["os"] = std::string(u.sysname) + " " + u.release + " " + u.machine;
#if defined(__clang__)
  m["compiler"] = std::string("Clang ") + __clang_version__;
#elif defined(__GNUC__)
  m["compiler"] = std::string("GCC ") + __VERSION__;
#endif
  return m;
}

// ---------------------------------------------------------------------------------------------
// metrics.csv

constexpr std::array<const char*, DENER_TERM_COUNT> kTermNames = {"bound", "collision", "capture", "distance",
                                                                  "network"};
static_assert(DENER_TERM_BOUND == 0 && DENER_TERM_COLLISION == 1 && DENER_TERM_CAPTURE == 2 &&
              DENER_TERM_DISTANCE == 3 && DENER_TERM_NETWORK == 4 && DENER_TERM_COUNT == 5);

std::vector<std::string> csv_columns() {
  std::vector<std::string> c = {"episode", "env_steps", "update_rounds", "pursuer_reward", "evader_reward"};
  for (const char* t : kTermNames) c.push_back(std::string("pursuer_") + t);
  for (const char* t : kTermNames) c.push_back(std::string("evader_") + t);
  for (const char* n : {"dist_min", "dist_mean", "dist_max", "captures", "mean_degree", "reach_share", "critic_loss",
                        "actor_loss", "noise_std", "elapsed_seconds"})
    c.push_back(n);
  return c;
}

std::string csv_header() {
  std::string h;
  for (const std::string& c : csv_columns()) h += (h.empty() ? "" : ",") + c;
  return h;
}

class MetricsCsv {
 public:
  MetricsCsv() = default;
  MetricsCsv(const MetricsCsv&) = delete;
  MetricsCsv& operator=(const MetricsCsv&) = delete;
  ~MetricsCsv() {
    if (f_) std::fclose(f_);
  }

  // A new file with the header.
  void create(const fs::path& path) {
    open(path, "w");
    std::fprintf(f_, "%s\n", csv_header().c_str());
    flush();
  }

  // An existing file cut to the rows of episodes < episodes (a checkpoint's count), then opened
  // for appending. Returns the rows kept; *elapsed receives the last kept row's elapsed_seconds.
  int64_t resume(const fs::path& path, int64_t episodes, double* elapsed, std::string* warning) {
    *elapsed = 0.0;
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      create(path);
      *warning = path.string() + " was missing: started a new one (rows of episodes before " +
                 std::to_string(episodes) + " are lost)";
      return 0;
    }
    const std::string text = read_file(path);
    const size_t n_cols = csv_columns().size();
    std::string out = csv_header() + "\n";
    size_t pos = text.find('\n');
    if (pos == std::string::npos || text.substr(0, pos) != csv_header())
      throw RuntimeError(path.string() + " does not start with the header this dener writes; move it away to resume");
    int64_t kept = 0;
    ++pos;
    while (pos < text.size()) {
      const size_t end = text.find('\n', pos);
      if (end == std::string::npos) break;  // a torn last row (a crash while writing)
      const std::string row = text.substr(pos, end - pos);
      pos = end + 1;
      if (static_cast<size_t>(std::count(row.begin(), row.end(), ',')) + 1 != n_cols) break;
      const int64_t ep = std::strtoll(row.c_str(), nullptr, 10);
      if (ep != kept || ep >= episodes) break;  // rows must be 0, 1, 2, ... up to the checkpoint
      out += row + "\n";
      ++kept;
      *elapsed = std::strtod(row.c_str() + row.rfind(',') + 1, nullptr);
    }
    if (kept != episodes)
      *warning = path.string() + " holds rows for " + std::to_string(kept) + " of the checkpoint's " +
                 std::to_string(episodes) + " episodes";
    write_text_file(path.string(), out);
    open(path, "a");
    return kept;
  }

  void write(const dener_episode_metrics& m, double elapsed) {
    char buf[1024];
    int n = std::snprintf(buf, sizeof buf, "%" PRId64 ",%" PRId64 ",%" PRId64 ",%.9g,%.9g", m.episode, m.env_steps,
                          m.update_rounds, m.pursuer_reward, m.evader_reward);
    auto add = [&](double v) {
      if (n > 0 && static_cast<size_t>(n) < sizeof buf)
        n += std::snprintf(buf + n, sizeof buf - static_cast<size_t>(n), ",%.9g", v);
    };
    for (double v : m.pursuer_terms) add(v);
    for (double v : m.evader_terms) add(v);
    for (double v : {m.dist_min, m.dist_mean, m.dist_max, m.captures, m.mean_degree, m.reach_share, m.critic_loss,
                     m.actor_loss, m.noise_std, elapsed})
      add(v);
    if (n < 0 || static_cast<size_t>(n) >= sizeof buf - 1) throw RuntimeError("metrics.csv: row too long");
    buf[n++] = '\n';
    if (std::fwrite(buf, 1, static_cast<size_t>(n), f_) != static_cast<size_t>(n))
      throw RuntimeError("cannot write " + path_.string() + ": " + std::strerror(errno));
    // Flush every few rows and at least once a second: a crash loses at most a few rows.
    const auto now = Clock::now();
    if (++pending_ >= 16 || now - last_flush_ > std::chrono::seconds(1)) flush();
  }

  void flush() {
    if (!f_) return;
    if (std::fflush(f_) != 0) throw RuntimeError("cannot write " + path_.string() + ": " + std::strerror(errno));
    pending_ = 0;
    last_flush_ = Clock::now();
  }

 private:
  void open(const fs::path& path, const char* mode) {
    if (f_) std::fclose(f_);
    path_ = path;
    f_ = std::fopen(path.c_str(), mode);
    if (!f_) throw RuntimeError("cannot open '" + path.string() + "' for writing: " + std::strerror(errno));
  }

  std::FILE* f_ = nullptr;
  fs::path path_;
  int pending_ = 0;
  Clock::time_point last_flush_ = Clock::now();
};

// ---------------------------------------------------------------------------------------------
// Progress: a redrawn bar on a terminal, plain lines every ~2 s otherwise (stderr).

class ProgressView {
 public:
  // start: the episode this session starts from; elapsed_base: the run's elapsed seconds then.
  ProgressView(bool tty, int64_t start, int64_t total, double elapsed_base)
      : tty_(tty), start_(start), total_(total), elapsed_base_(elapsed_base) {}

  void episode(const dener_episode_metrics& m, double elapsed) {
    window_.push_back({m.pursuer_reward, m.dist_mean, elapsed});
    if (window_.size() > kWindow) window_.pop_front();
    episodes_ = m.episode + 1;
    elapsed_ = elapsed;
    const auto now = Clock::now();
    if (now - last_draw_ < (tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(2000))) return;
    last_draw_ = now;
    draw();
  }

  // A message on its own line (the bar is redrawn below it on the next episode).
  void message(const std::string& text) {
    if (tty_ && drawn_) std::fputs("\r\x1b[K", stderr);
    std::fprintf(stderr, "%s\n", text.c_str());
    drawn_ = false;
  }

  // Plain lines only (checkpoint notes would clutter a terminal).
  void note(const std::string& text) {
    if (!tty_) message(text);
  }

  // The final state, then a newline.
  void finish() {
    if (episodes_ <= start_) return;
    draw();
    if (tty_) std::fputc('\n', stderr);
    drawn_ = false;
  }

 private:
  struct Sample {
    double reward, dist, t;
  };
  static constexpr size_t kWindow = 100;

  void draw() {
    double reward = 0.0, dist = 0.0;
    for (const Sample& s : window_) {
      reward += s.reward;
      dist += s.dist;
    }
    const double n = static_cast<double>(std::max<size_t>(window_.size(), 1));
    reward /= n;
    dist /= n;
    // Episodes per second over the window (the recent rate), else over this session.
    double rate = 0.0;
    if (window_.size() >= 2 && window_.back().t - window_.front().t > 0.05)
      rate = static_cast<double>(window_.size() - 1) / (window_.back().t - window_.front().t);
    else if (elapsed_ - elapsed_base_ > 0.0)
      rate = static_cast<double>(episodes_ - start_) / (elapsed_ - elapsed_base_);
    const double eta = rate > 0.0 ? static_cast<double>(std::max<int64_t>(total_ - episodes_, 0)) / rate : NAN;
    const std::string tail = "  " + fmt("%.0f", rate) + " ep/s  ETA " + duration_text(eta) + "  R_p " +
                             fmt("%.3g", reward) + "  dist " + fmt("%.3f", dist);
    if (tty_) {
      constexpr int kBar = 20;
      const double frac = total_ > 0 ? std::clamp(static_cast<double>(episodes_) / static_cast<double>(total_), 0.0, 1.0) : 1.0;
      const int full = static_cast<int>(frac * kBar + 1e-9);
      std::string bar(static_cast<size_t>(full), '#');
      bar.append(static_cast<size_t>(kBar - full), '.');
      std::fprintf(stderr, "\r[%s] %" PRId64 "/%" PRId64 " ep%s\x1b[K", bar.c_str(), episodes_, total_, tail.c_str());
      drawn_ = true;
    } else {
      std::fprintf(stderr, "train: episode %" PRId64 "/%" PRId64 " (%.1f%%)%s  elapsed %s\n", episodes_, total_,
                   total_ > 0 ? 100.0 * static_cast<double>(episodes_) / static_cast<double>(total_) : 100.0,
                   tail.c_str(), duration_text(elapsed_).c_str());
    }
    std::fflush(stderr);
  }

  bool tty_;
  int64_t start_, total_;
  double elapsed_base_;
  int64_t episodes_ = 0;
  double elapsed_ = 0.0;
  std::deque<Sample> window_;
  Clock::time_point last_draw_ = Clock::now();
  bool drawn_ = false;
};

// ---------------------------------------------------------------------------------------------
// The train callback

struct TrainContext {
  MetricsCsv* csv = nullptr;
  ProgressView* view = nullptr;
  int64_t n_worlds = 1;
  double elapsed_base = 0.0;  // elapsed_seconds of the run before this process (resume)
  Clock::time_point start;
  std::exception_ptr error;
};

int32_t on_episode(const dener_episode_metrics* m, void* user) noexcept {
  auto* c = static_cast<TrainContext*>(user);
  try {
    const double elapsed = c->elapsed_base + std::chrono::duration<double>(Clock::now() - c->start).count();
    c->csv->write(*m, elapsed);
    c->view->episode(*m, elapsed);
  } catch (...) {
    c->error = std::current_exception();
    return 1;
  }
  // Worlds finish their episodes together; stopping at the last world of a batch keeps every
  // finished episode in metrics.csv (the trainer finishes the batch either way, but calls back
  // only until a stop is asked for).
  if (g_signal != 0 && (m->episode + 1) % c->n_worlds == 0) return 1;
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Checkpoints

constexpr double kReplayLimitBytes = 1024.0 * 1024.0 * 1024.0;

// Bytes of the replay buffer rows a checkpoint would hold (float32 rows of obs, next_obs,
// actions, rewards, critic state, next state, done).
double replay_bytes(const Config& cfg, const dener_world_info& info, int64_t env_steps) {
  const double rows = static_cast<double>(std::min<int64_t>(env_steps, cfg.trainer.replay_capacity));
  const double obs = static_cast<double>(info.n_agents) * info.obs_stride;
  const double state =
      cfg.trainer.critic_input == DENER_CRITIC_STATE ? 4.0 * info.n_agents + 2.0 * info.n_obstacles : 0.0;
  return rows * 4.0 * (2.0 * obs + 2.0 * info.n_agents + info.n_agents + 2.0 * state + 1.0);
}

struct Checkpointer {
  const dener_trainer* trainer;
  fs::path path;
  const Config* cfg;
  dener_world_info info;
  ProgressView* view;
  bool warned = false;
  int64_t last_saved = -1;

  void save(int64_t episode) {
    const Progress p = trainer_progress(trainer);
    const double bytes = replay_bytes(*cfg, info, p.env_steps);
    const bool include_replay = bytes <= kReplayLimitBytes;
    if (!include_replay && !warned) {
      view->message("dener: warning: the replay buffer holds " + fmt("%.2f", bytes / kReplayLimitBytes) +
                    " GiB (more than 1 GiB): checkpoints leave it out from now on, so a resumed run refills it "
                    "and is no longer bit-identical to an uninterrupted one");
      warned = true;
    }
    const auto t0 = Clock::now();
    check(dener_trainer_save(trainer, path.c_str(), include_replay ? 1 : 0), "dener_trainer_save");
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    view->note("train: checkpoint at episode " + std::to_string(episode) + " (" + fmt("%.1f", s) + " s" +
               (include_replay ? "" : ", without replay") + ")");
    last_saved = episode;
  }
};

// ---------------------------------------------------------------------------------------------

fs::path default_run_dir(const std::string& config_path, std::chrono::system_clock::time_point now) {
  const std::string stem = config_path.empty() ? "default" : fs::path(config_path).stem().string();
  const fs::path base = fs::path("runs") / (stem + "-" + utc_time(now, "%Y%m%dT%H%M%SZ"));
  fs::path p = base;
  std::error_code ec;
  for (int i = 2; fs::exists(p, ec); ++i) p = base.string() + "-" + std::to_string(i);
  return p;
}

std::string describe_world(const dener_world_config& w) {
  std::string proto = world_enum_name("protocol", w.protocol);
  if (w.protocol == DENER_PROTOCOL_KNN) proto += " (k = " + std::to_string(w.knn_k) + ")";
  if (w.protocol == DENER_PROTOCOL_CR) proto += " (d_cr = " + fmt("%g", w.d_cr) + " m)";
  const std::string side = fmt("%g", 2 * w.arena_half_size);
  return std::to_string(w.n_pursuers) + " pursuers, " + std::to_string(w.n_evaders) +
         (w.n_evaders == 1 ? " evader, " : " evaders, ") + std::to_string(w.n_obstacles) + " obstacles; arena " +
         side + " m x " + side + " m; " + std::to_string(w.episode_length) + " steps per episode; protocol " + proto;
}

}  // namespace

int run_train(const TrainOptions& opt) {
  const auto wall_start = std::chrono::system_clock::now();
  Config cfg = default_config();
  Config from_checkpoint = default_config();
  std::string origin;
  fs::path dir;
  TrainerPtr trainer;
  std::error_code ec;

  // 1. The config, and the trainer: new, or loaded from the run's checkpoint.
  if (opt.resume) {
    if (opt.out_dir.empty()) throw UsageError("--resume needs --out DIR: the run directory to continue");
    dir = opt.out_dir;
    const fs::path ckpt = dir / "checkpoint.safetensors";
    if (!fs::exists(ckpt, ec)) throw UsageError("--resume: " + ckpt.string() + " does not exist: there is no run to continue");
    dener_trainer* raw = nullptr;
    check(dener_trainer_load(ckpt.c_str(), &raw), ("cannot resume from " + ckpt.string()).c_str());
    trainer.reset(raw);
    trainer_configs(trainer.get(), from_checkpoint.world, from_checkpoint.trainer);
    if (!opt.config_path.empty()) {
      load_config_file(opt.config_path, cfg);
      origin = opt.config_path;
    } else if (fs::exists(dir / "config.toml", ec)) {
      origin = (dir / "config.toml").string();
      load_config_file(origin, cfg);
    } else {
      cfg.world = from_checkpoint.world;
      cfg.trainer = from_checkpoint.trainer;
      origin = ckpt.string();
    }
  } else {
    if (!opt.config_path.empty()) load_config_file(opt.config_path, cfg);
    origin = opt.config_path.empty() ? "defaults" : opt.config_path;
  }
  for (const std::string& s : opt.overrides) apply_override(s, cfg);
  if (!opt.overrides.empty()) origin += " with --set";
  if (opt.episodes) cfg.loop.episodes = *opt.episodes;
  validate_config(cfg, origin);

  if (opt.resume) {
    const std::string diff = first_library_difference(cfg, from_checkpoint, "the checkpoint");
    if (!diff.empty())
      throw UsageError("config: " + origin + ": " + diff +
                       "; a resumed run keeps its checkpoint's [world] and [train] config (only train.episodes, "
                       "train.checkpoint_every and [eval] may change)");
  } else {
    dener_trainer* raw = nullptr;
    if (dener_trainer_create(&cfg.world, &cfg.trainer, &raw) != DENER_OK) {
      const std::string msg = dener_last_error();
      if (auto named = config_error_from_library(msg, origin)) throw UsageError(*named);
      throw RuntimeError(msg);
    }
    trainer.reset(raw);
    dir = opt.out_dir.empty() ? default_run_dir(opt.config_path, wall_start) : fs::path(opt.out_dir);
    if (fs::exists(dir / "checkpoint.safetensors", ec) || fs::exists(dir / "metrics.csv", ec))
      throw UsageError("'" + dir.string() + "' already holds a run: continue it with --resume, or choose another --out");
    fs::create_directories(dir, ec);
    if (ec) throw RuntimeError("cannot create the run directory '" + dir.string() + "': " + ec.message());
  }

  const Progress p0 = trainer_progress(trainer.get());
  const int64_t total = cfg.loop.episodes;
  dener_world_info info{};
  {
    const WorldPtr probe = make_world(cfg.world);
    info = world_info(probe.get());
  }

  // 2. config.toml and run.json.
  const std::string start_time = utc_time(wall_start, "%Y-%m-%dT%H:%M:%SZ");
  {
    std::vector<std::string> comment = {
        "The effective config of the dener train run in " + dir.string() + " (written by dener " + dener_version() + ", " +
            start_time + ").",
        "Source: " + origin + ". Every key is listed; `dener train` reads this file again on --resume."};
    write_text_file((dir / "config.toml").string(), to_toml(cfg, comment));

    nlohmann::ordered_json run;
    const fs::path run_path = dir / "run.json";
    if (opt.resume && fs::exists(run_path, ec)) {
      try {
        run = nlohmann::ordered_json::parse(read_file(run_path));
      } catch (const std::exception&) {
        run = nlohmann::ordered_json();
      }
    }
    nlohmann::ordered_json resume_entry = {{"start_time", start_time},
                                           {"from_episode", p0.episodes},
                                           {"argv", opt.argv},
                                           {"machine", machine_json()}};
    if (!run.is_object() || !opt.resume) {
      run = nlohmann::ordered_json::object();
      run["command"] = "train";
      run["argv"] = opt.argv;
      run["dener_version"] = dener_version();
      run["abi_version"] = dener_abi_version();
      run["header_version"] = DENER_VERSION;
      run["header_abi_version"] = DENER_ABI_VERSION;
      run["config_file"] = opt.config_path.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(opt.config_path);
      run["overrides"] = opt.overrides;
      run["run_dir"] = dir.string();
      run["start_time"] = start_time;
      run["machine"] = machine_json();
      run["resumes"] = nlohmann::ordered_json::array();
    }
    if (opt.resume) run["resumes"].push_back(std::move(resume_entry));
    run["seed"] = {{"world", cfg.world.seed}, {"train", cfg.trainer.seed}, {"eval", cfg.eval.seed}};
    run["episodes"] = total;
    run["config"] = config_json(cfg);
    write_text_file(run_path.string(), run.dump(2) + "\n");
  }

  // 3. metrics.csv.
  MetricsCsv csv;
  double elapsed_base = 0.0;
  std::string csv_warning;
  if (opt.resume)
    csv.resume(dir / "metrics.csv", p0.episodes, &elapsed_base, &csv_warning);
  else
    csv.create(dir / "metrics.csv");
  const bool tty = isatty(fileno(stderr)) != 0;
  ProgressView view(tty, p0.episodes, total, elapsed_base);
  if (!csv_warning.empty()) view.message("dener: warning: " + csv_warning);

  std::fprintf(stderr, "dener train: %s\n  %s\n  config %s\n  episodes %" PRId64 " -> %" PRId64
                       " (%d world%s, %d thread%s), checkpoint every %" PRId64 " episodes\n",
               dir.c_str(), describe_world(cfg.world).c_str(), origin.c_str(), p0.episodes, total,
               cfg.trainer.n_worlds, cfg.trainer.n_worlds == 1 ? "" : "s", cfg.trainer.n_threads,
               cfg.trainer.n_threads == 1 ? "" : "s", cfg.loop.checkpoint_every);
  if (p0.episodes >= total)
    view.message("train: the run is at episode " + std::to_string(p0.episodes) + " of " + std::to_string(total) +
                 ": nothing to train");

  // 4. Train, one checkpoint interval per call.
  const SignalGuard signals;
  TrainContext ctx;
  ctx.csv = &csv;
  ctx.view = &view;
  ctx.n_worlds = std::max<int64_t>(cfg.trainer.n_worlds, 1);
  ctx.elapsed_base = elapsed_base;
  ctx.start = Clock::now();
  Checkpointer ckpt{trainer.get(), dir / "checkpoint.safetensors", &cfg, info, &view};
  if (opt.resume) ckpt.last_saved = p0.episodes;

  int64_t done = p0.episodes;
  const int64_t every = cfg.loop.checkpoint_every;
  while (done < total && g_signal == 0) {
    int64_t chunk = total - done;
    if (every > 0) chunk = std::min(chunk, every - done % every);
    const dener_status st = dener_trainer_train(trainer.get(), chunk, on_episode, &ctx);
    if (ctx.error) std::rethrow_exception(ctx.error);
    check(st, "dener_trainer_train");
    done = trainer_progress(trainer.get()).episodes;
    csv.flush();
    if (done < total && g_signal == 0) ckpt.save(done);
  }
  view.finish();
  csv.flush();
  const Progress p1 = trainer_progress(trainer.get());
  const double train_seconds = std::chrono::duration<double>(Clock::now() - ctx.start).count();

  // 5. The final checkpoint and the policy.
  if (ckpt.last_saved != p1.episodes) ckpt.save(p1.episodes);
  const fs::path policy_path = dir / "policy.safetensors";
  check(dener_trainer_export_policy(trainer.get(), policy_path.c_str()), "dener_trainer_export_policy");

  const int64_t trained = p1.episodes - p0.episodes;
  std::printf("dener train: %s: episodes %" PRId64 " -> %" PRId64 " in %s (%.1f episodes/s), %" PRId64
              " env steps, %" PRId64 " update rounds\n",
              dir.c_str(), p0.episodes, p1.episodes, duration_text(train_seconds).c_str(),
              train_seconds > 0 ? static_cast<double>(trained) / train_seconds : 0.0, p1.env_steps, p1.update_rounds);
  std::fflush(stdout);

  if (g_signal != 0) {
    const int sig = g_signal;
    view.message(std::string("dener: interrupted by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") + " at episode " +
                 std::to_string(p1.episodes) + ": wrote " + ckpt.path.string() + " and " + policy_path.string() +
                 "; continue with: dener train --resume --out " + dir.string());
    return 128 + sig;
  }

  // 6. The evaluation.
  if (cfg.eval.episodes > 0) {
    EvalReport r;
    try {
      r = evaluate_policy(policy_path.string(), cfg.eval.episodes, cfg.eval.seed, [] { return g_signal != 0; });
    } catch (const RuntimeError&) {
      if (g_signal == 0) throw;
      view.message("dener: evaluation interrupted; the run is complete, evaluate it with: dener eval " + dir.string());
      return 128 + g_signal;
    }
    std::printf("\n");
    print_eval_table(std::cout, r);
    write_text_file((dir / "eval.json").string(), eval_json(r).dump(2) + "\n");
    std::cout << "\nwrote " << (dir / "eval.json").string() << "\n" << std::flush;
    leave_episode_images(policy_path.string(), cfg.eval.seed, dir.string());
  }
  return 0;
}

}  // namespace dener_cli
