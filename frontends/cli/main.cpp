// dener: the command-line front end. It uses only the C ABIs, libdener's and libdener_render's
// through the C++ binding (dener.hpp, render.hpp), libdener_dds's directly.
//   dener sim [CONFIG.toml] [--set key=value]... [--episodes N] [--seed S] [--policy P] [--json FILE]
//   dener train [CONFIG.toml] [--set key=value]... [--out DIR] [--resume] [--episodes N]
//   dener eval RUN_DIR|POLICY.safetensors [--episodes N] [--seed S] [--json FILE]
//   dener render RUN_DIR|POLICY [--seed S] [--out FILE.png|FILE.mp4] [--what snapshot|trajectory|video]
//   dener sweep SPEC.toml --out DIR [--executor local|slurm] [-j N] [--dry-run] ...; sweep run-one|status DIR
//   dener report SWEEP_DIR [--out DIR] [--compare paper] [--skip-first N] [--no-figures]
//   dener bench [--quick]
//   dener keystore init DIR; keystore create-enclave DIR ENCLAVE --role ground|proxy|observer|any
//   dener deploy --policy FILE --pursuers cf1,.. --evader cf6 [--mode native|ros2] ...   (with DDS)
//   dener simproxy --drones cf1,..,cf6 --evader cf6 [--mode native|ros2] ...             (with DDS)
//   dener version
// Errors print "dener: error: <message>" to stderr; the exit status is 2 for usage errors
// (bad options, config files, --set) and 1 for failures at run time (errors.hpp). No exception
// escapes.
#include <CLI/CLI.hpp>

#include <dener/dener.hpp>

#include <charconv>
#include <cstdio>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "errors.hpp"

namespace dener_cli {

int run_version() {
  const std::string version(dener::version());
  std::printf("dener %s\n", version.c_str());
  std::printf("library version %s, ABI version %d (built against dener.h %s, ABI %d)\n", version.c_str(),
              dener::abi_version(), DENER_VERSION, DENER_ABI_VERSION);
  if (dener::abi_version() != DENER_ABI_VERSION)
    std::fprintf(stderr, "dener: warning: the library's ABI %d differs from this program's %d\n",
                 dener::abi_version(), DENER_ABI_VERSION);
  return 0;
}

namespace {

// A subcommand, once app.parse has run: its exit status if it was the one given, else nullopt.
using Command = std::function<std::optional<int>()>;

int error(const char* msg, int status) {
  std::fprintf(stderr, "dener: error: %s\n", msg);
  return status;
}

// A seed option: 0 .. 2^64-1, parsed here (CLI11's integer parsing stops at 2^63-1). The text
// stays in `text` (empty: not given) and the number goes to `value`.
void add_seed_option(CLI::App* cmd, const std::string& help, std::string& text, uint64_t& value,
                     const std::string& type_name) {
  auto parse = [&value](std::string& v) -> std::string {
    const char* end = v.data() + v.size();
    const auto r = std::from_chars(v.data(), end, value);
    if (v.empty() || r.ec != std::errc{} || r.ptr != end) return "'" + v + "' is not an integer in 0 .. 2^64-1";
    return {};
  };
  cmd->add_option("--seed", text, help)->type_name(type_name)->check(CLI::Validator(parse, ""));
}

// --set KEY=VALUE (repeatable), of sim and train.
void add_set_option(CLI::App* cmd, std::vector<std::string>& overrides, const std::string& example) {
  cmd->add_option("--set", overrides, "Override a config key, e.g. --set " + example + " (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

Command add_sim_command(CLI::App& app) {
  struct State {
    SimOptions opt;
    std::string seed_text;
    uint64_t seed = 0;
  };
  auto s = std::make_shared<State>();
  CLI::App* sim = app.add_subcommand("sim", "Run episodes of the world with a scripted policy and summarise them");
  sim->add_option("config", s->opt.config_path, "TOML config file ([world] table); defaults if omitted")
      ->type_name("CONFIG.toml");
  add_set_option(sim, s->opt.overrides, "world.n_pursuers=10");
  sim->add_option("--episodes", s->opt.episodes, "Number of episodes (default 3)")
      ->check(CLI::Range(int64_t{1}, int64_t{1000000000}));
  add_seed_option(sim, "Seed of the episodes, 0 .. 2^64-1 (overrides world.seed)", s->seed_text, s->seed, "SEED");
  sim->add_option("--policy", s->opt.policy,
                  "chase: pursuers head for the evader, which flees its nearest pursuer within the arena; "
                  "random: uniform commands in [-1, 1]^2 (default chase)")
      ->check(CLI::IsMember({"chase", "random"}));
  sim->add_option("--json", s->opt.json_path, "Also write the summary as JSON to FILE ('-': stdout)")
      ->type_name("FILE");
  return [s, sim]() -> std::optional<int> {
    if (!*sim) return std::nullopt;
    if (!s->seed_text.empty()) s->opt.seed = s->seed;
    return run_sim(s->opt);
  };
}

Command add_train_command(CLI::App& app, std::vector<std::string> argv) {
  struct State {
    TrainOptions opt;
    int64_t episodes = 0;
    CLI::Option* episodes_opt = nullptr;
  };
  auto s = std::make_shared<State>();
  s->opt.argv = std::move(argv);
  CLI::App* train = app.add_subcommand(
      "train", "Train the pursuers and the evader (MADDPG) into a run directory, then evaluate the policy");
  train->footer(
      "The run directory holds config.toml (the effective config), run.json (config, seeds, versions, machine), "
      "metrics.csv (one row per episode), checkpoint.safetensors, policy.safetensors and eval.json. "
      "SIGINT/SIGTERM stop after the current episode, write the checkpoint and the policy and exit 130/143; "
      "--resume --out DIR continues.");
  train->add_option("config", s->opt.config_path,
                    "TOML config file ([world], [train], [eval] tables); defaults if omitted (with --resume: "
                    "DIR/config.toml)")
      ->type_name("CONFIG.toml");
  add_set_option(train, s->opt.overrides, "train.episodes=200");
  train->add_option("--out", s->opt.out_dir, "Run directory (default runs/<config stem>-<UTC time>)")
      ->type_name("DIR");
  train->add_flag("--resume", s->opt.resume,
                  "Continue the run in --out DIR from its checkpoint up to train.episodes episodes");
  s->episodes_opt =
      train->add_option("--episodes", s->episodes, "Total episodes of the run (overrides train.episodes)")
          ->type_name("N")
          ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  return [s, train]() -> std::optional<int> {
    if (!*train) return std::nullopt;
    if (s->episodes_opt->count() > 0) s->opt.episodes = s->episodes;
    return run_train(s->opt);
  };
}

Command add_eval_command(CLI::App& app) {
  struct State {
    EvalOptions opt;
    int64_t episodes = 0;
    CLI::Option* episodes_opt = nullptr;
    std::string seed_text;
    uint64_t seed = 0;
  };
  auto s = std::make_shared<State>();
  CLI::App* eval = app.add_subcommand(
      "eval", "Evaluate a policy on fixed seeds: min / ave / max distance to the target, capture rate (Table II)");
  eval->add_option("policy", s->opt.path, "A run directory (its policy.safetensors), a policy or a checkpoint file")
      ->type_name("RUN_DIR|POLICY")
      ->required();
  s->episodes_opt =
      eval->add_option("--episodes", s->episodes, "Evaluation episodes (default: the run's eval.episodes, else 100)")
          ->type_name("N")
          ->check(CLI::Range(int64_t{1}, int64_t{100000000}));
  add_seed_option(eval, "Episode k is reset with seed S + k (default: the run's eval.seed, else 12345)", s->seed_text,
                  s->seed, "S");
  eval->add_option("--json", s->opt.json_path,
                   "Where to write the JSON report (default: eval.json next to the policy; '-': stdout)")
      ->type_name("FILE");
  return [s, eval]() -> std::optional<int> {
    if (!*eval) return std::nullopt;
    if (s->episodes_opt->count() > 0) s->opt.episodes = s->episodes;
    if (!s->seed_text.empty()) s->opt.seed = s->seed;
    return run_eval(s->opt);
  };
}

Command add_render_command(CLI::App& app) {
  struct State {
    RenderOptions opt;
    std::string seed_text;
    uint64_t seed = 0;
  };
  auto s = std::make_shared<State>();
  CLI::App* render = app.add_subcommand(
      "render", "Roll out one evaluation episode of a policy and draw it: final-state snapshot, trajectories or video");
  render->add_option("policy", s->opt.path, "A run directory (its policy.safetensors), a policy or a checkpoint file")
      ->type_name("RUN_DIR|POLICY")
      ->required();
  add_seed_option(render,
                  "The episode's reset seed (default: the run's eval.seed, i.e. its evaluation episode 0, else 12345)",
                  s->seed_text, s->seed, "S");
  render->add_option("--out", s->opt.out,
                     "Output file: .png for a snapshot or trajectory, .mp4 or .avi for a video (default "
                     "RUN_DIR/render-<what>-seed<S>.png|.mp4)")
      ->type_name("FILE");
  render->add_option("--what", s->opt.what,
                     "snapshot: the final state with network edges; trajectory: every agent's path; video: one frame "
                     "per step (MP4 where OpenCV's FFmpeg backend can, else Motion-JPEG AVI). Default: from --out's "
                     "extension, else snapshot")
      ->check(CLI::IsMember({"snapshot", "trajectory", "video"}));
  render->add_option("--size", s->opt.size_px, "Image size in pixels, square (default 800)")
      ->check(CLI::Range(int32_t{16}, int32_t{8192}));
  render->add_option("--fps", s->opt.fps, "Video frames per second (default 10: the world's real time at dt = 0.1 s)")
      ->check(CLI::Range(0.1, 1000.0));
  return [s, render]() -> std::optional<int> {
    if (!*render) return std::nullopt;
    if (!s->seed_text.empty()) s->opt.seed = s->seed;
    return run_render(s->opt);
  };
}

Command add_sweep_command(CLI::App& app) {
  struct State {
    SweepOptions opt;
    SweepRunOneOptions one;
    SweepStatusOptions status;
  };
  auto s = std::make_shared<State>();
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Train a grid of runs (a spec's axes) into one folder, on this machine or as a Slurm job array");
  sweep->footer(
      "A spec (TOML) names a base config, [axes] (config keys, each with a list of values: every combination is "
      "a point) and [set] (overrides of every point). Running the same command again skips finished points and "
      "resumes the others from their checkpoints; failed points are retried.");
  sweep->add_option("spec", s->opt.spec_path, "The sweep spec")->type_name("SPEC.toml");
  sweep->add_option("--out", s->opt.out_dir, "The sweep's folder (its manifest, one run folder per point, logs)")
      ->type_name("DIR");
  sweep->add_option("--executor", s->opt.executor, "local: a process pool here (default); slurm: one sbatch array job")
      ->check(CLI::IsMember({"local", "slurm"}));
  sweep->add_option("-j,--jobs", s->opt.jobs, "local: runs at a time (default: one per core)")
      ->check(CLI::Range(1, 4096));
  sweep->add_flag("--dry-run", s->opt.dry_run, "List the points (and, for slurm, print the job script); run nothing");
  sweep->add_flag("--wait", s->opt.wait, "slurm: wait for the job to end (sbatch --wait), then report");
  sweep->add_option("--partition", s->opt.partition, "slurm: #SBATCH --partition")->type_name("NAME");
  sweep->add_option("--time", s->opt.time, "slurm: #SBATCH --time, per point (e.g. 02:00:00)")->type_name("TIME");
  sweep->add_option("--mem", s->opt.mem, "slurm: #SBATCH --mem, per point (e.g. 8G)")->type_name("SIZE");
  sweep->add_option("--cpus-per-task", s->opt.cpus_per_task, "slurm: CPUs per point, its train.n_threads (default 2)")
      ->check(CLI::Range(1, 1024));
  sweep->add_option("--max-parallel", s->opt.max_parallel, "slurm: at most M points at once (--array=...%M)")
      ->type_name("M")
      ->check(CLI::Range(1, 100000));
  sweep->add_option("--sbatch", s->opt.sbatch_lines, "slurm: another #SBATCH line, e.g. --sbatch=--qos=long (repeatable)")
      ->type_name("LINE")
      ->allow_extra_args(false);

  CLI::App* one = sweep->add_subcommand("run-one", "Run one point of a sweep (what each local process and array task runs)");
  one->add_option("dir", s->one.dir, "The sweep's folder")->type_name("DIR")->required();
  one->add_option("--index", s->one.index, "The point")->type_name("K")->required()->check(CLI::NonNegativeNumber);
  one->add_option("--threads", s->one.threads, "train.n_threads of a new run (default: the config's)")
      ->check(CLI::Range(0, 1024));
  CLI::App* status = sweep->add_subcommand("status", "Each point's state (done, running, failed, interrupted, pending), "
                                                     "with squeue/sacct for a Slurm sweep");
  status->add_option("dir", s->status.dir, "The sweep's folder")->type_name("DIR")->required();
  sweep->require_subcommand(0, 1);
  return [s, sweep, one, status]() -> std::optional<int> {
    if (!*sweep) return std::nullopt;
    if (*one) return run_sweep_one(s->one);
    if (*status) return run_sweep_status(s->status);
    if (s->opt.spec_path.empty()) throw UsageError("sweep: a spec is required (dener sweep SPEC.toml --out DIR)");
    if (s->opt.out_dir.empty()) throw UsageError("sweep: --out DIR is required: the sweep's folder");
    return run_sweep(s->opt);
  };
}

Command add_report_command(CLI::App& app) {
  auto opt = std::make_shared<ReportOptions>();
  CLI::App* report = app.add_subcommand(
      "report", "Tables (report.md, table.csv) and figures of a sweep: mean ± std over seeds per group of points");
  report->add_option("dir", opt->dir, "The sweep's folder (dener sweep --out)")->type_name("SWEEP_DIR")->required();
  report->add_option("--out", opt->out_dir, "Where the report goes (default: the sweep's folder)")->type_name("DIR");
  report->add_option("--skip-first", opt->skip_first,
                     "Training episodes left out of the training averages (default 2000, as the paper)")
      ->type_name("N")
      ->check(CLI::NonNegativeNumber);
  report->add_option("--window", opt->window,
                     "Episodes of the moving average whose convergence (within 5% of its final value) is reported "
                     "(default 1000)")
      ->type_name("N")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  report->add_option("--compare", opt->compare, "paper: the paper's Table II/III numbers beside dener's")
      ->check(CLI::IsMember({"paper"}));
  report->add_flag("--no-figures", opt->no_figures, "Tables only (the figures need python3 with matplotlib)");
  return [opt, report]() -> std::optional<int> { return *report ? std::optional<int>(run_report(*opt)) : std::nullopt; };
}

Command add_keystore_command(CLI::App& app) {
  auto opt = std::make_shared<KeystoreOptions>();
  CLI::App* ks = app.add_subcommand("keystore", "A DDS Security keystore (SROS2 layout) for deploy --security");
  ks->footer("init makes the CA and the signed governance; create-enclave one identity with the permissions of its "
             "role. The files are those of ros2 security create_keystore / create_enclave.");
  ks->require_subcommand(1);
  CLI::App* init = ks->add_subcommand("init", "Make a keystore: its CA and the signed governance of the domain");
  init->add_option("dir", opt->dir, "The keystore folder")->type_name("DIR")->required();
  CLI::App* enc = ks->add_subcommand("create-enclave", "Make one identity (certificate and key) and sign its permissions");
  enc->add_option("dir", opt->dir, "The keystore folder")->type_name("DIR")->required();
  enc->add_option("enclave", opt->enclave, "The enclave's name, e.g. /dener/ground")->type_name("ENCLAVE")->required();
  enc->add_option("--role", opt->role, "What it may publish and subscribe: " + keystore_roles_help())
      ->required()
      ->check(CLI::IsMember({"ground", "proxy", "observer", "any"}));
  for (CLI::App* c : {init, enc})
    c->add_option("--domain", opt->domain, "The DDS domain granted (default: ROS_DOMAIN_ID, else 0)")
        ->type_name("ID")
        ->check(CLI::Range(int64_t{0}, int64_t{232}));
  return [opt, ks, init]() -> std::optional<int> {
    if (!*ks) return std::nullopt;
    opt->action = *init ? "init" : "create-enclave";
    return run_keystore(*opt);
  };
}

Command add_bench_command(CLI::App& app) {
  auto opt = std::make_shared<BenchOptions>();
  CLI::App* bench = app.add_subcommand("bench", "Time env steps per second through the C ABI (printed, not asserted)");
  bench->add_flag("--quick", opt->quick, "Short runs (0.2 s per figure)");
  return [opt, bench]() -> std::optional<int> { return *bench ? std::optional<int>(run_bench(*opt)) : std::nullopt; };
}

Command add_version_command(CLI::App& app) {
  CLI::App* version = app.add_subcommand("version", "Print the library and ABI versions");
  return [version]() -> std::optional<int> { return *version ? std::optional<int>(run_version()) : std::nullopt; };
}

// Every subcommand, in the order --help lists them.
std::vector<Command> add_commands(CLI::App& app, int argc, char** argv) {
  std::vector<Command> commands;
  commands.push_back(add_sim_command(app));
  commands.push_back(add_train_command(app, std::vector<std::string>(argv, argv + argc)));
  commands.push_back(add_eval_command(app));
  commands.push_back(add_render_command(app));
  commands.push_back(add_sweep_command(app));
  commands.push_back(add_report_command(app));
  commands.push_back(add_bench_command(app));
  commands.push_back(add_keystore_command(app));
  commands.push_back(add_version_command(app));
#ifdef DENER_CLI_WITH_DDS
  commands.push_back(add_dds_commands(app));  // deploy, simproxy (dds_commands.cpp)
#endif
  return commands;
}

int run(int argc, char** argv) {
  CLI::App app{"dener: drone swarms pursuing a faster evader (MPE world, DeNeR networking reward)", "dener"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "dener " + std::string(dener::version()));
  const std::vector<Command> commands = add_commands(app, argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);  // --help
    std::fprintf(stderr, "dener: error: %s\nRun 'dener --help' for usage.\n", e.what());
    return 2;
  }
  for (const Command& command : commands)
    if (const std::optional<int> rc = command()) return *rc;
  return error("no subcommand", 2);  // unreachable: require_subcommand(1)
}

}  // namespace
}  // namespace dener_cli

int main(int argc, char** argv) {
  try {
    return dener_cli::run(argc, argv);
  } catch (const dener_cli::UsageError& e) {
    return dener_cli::error(e.what(), 2);
  } catch (const std::exception& e) {
    return dener_cli::error(e.what(), 1);
  } catch (...) {
    return dener_cli::error("unknown exception", 1);
  }
}
