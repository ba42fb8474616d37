// dener: the command-line front end. It uses only the C ABIs, libdener's and libdener_render's
// through the C++ binding (dener.hpp, render.hpp), libdener_dds's directly.
//   dener sim [CONFIG.toml] [--set key=value]... [--episodes N] [--seed S] [--policy P] [--json FILE]
//   dener train [CONFIG.toml] [--set key=value]... [--out DIR] [--resume] [--episodes N]
//   dener eval RUN_DIR|POLICY.safetensors [--episodes N] [--seed S] [--json FILE]
//   dener render RUN_DIR|POLICY [--seed S] [--out FILE.png|FILE.mp4] [--what snapshot|trajectory|video]
//   dener bench [--quick]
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
#include <string>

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

int error(const char* msg, int status) {
  std::fprintf(stderr, "dener: error: %s\n", msg);
  return status;
}

int run(int argc, char** argv) {
  CLI::App app{"dener: drone swarms pursuing a faster evader (MPE world, DeNeR networking reward)", "dener"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "dener " + std::string(dener::version()));

  // A seed option: 0 .. 2^64-1, parsed here (CLI11's integer parsing stops at 2^63-1).
  auto seed_validator = [](uint64_t& out) {
    return CLI::Validator(
        [&out](std::string& v) -> std::string {
          const char* end = v.data() + v.size();
          const auto r = std::from_chars(v.data(), end, out);
          if (v.empty() || r.ec != std::errc{} || r.ptr != end) return "'" + v + "' is not an integer in 0 .. 2^64-1";
          return {};
        },
        "");
  };

  SimOptions sim_opt;
  uint64_t seed = 0;
  CLI::App* sim = app.add_subcommand("sim", "Run episodes of the world with a scripted policy and summarise them");
  sim->add_option("config", sim_opt.config_path, "TOML config file ([world] table); defaults if omitted")
      ->type_name("CONFIG.toml");
  sim->add_option("--set", sim_opt.overrides, "Override a config key, e.g. --set world.n_pursuers=10 (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  sim->add_option("--episodes", sim_opt.episodes, "Number of episodes (default 3)")
      ->check(CLI::Range(int64_t{1}, int64_t{1000000000}));
  std::string seed_text;
  sim->add_option("--seed", seed_text, "Seed of the episodes, 0 .. 2^64-1 (overrides world.seed)")
      ->type_name("SEED")
      ->check(seed_validator(seed));
  sim->add_option("--policy", sim_opt.policy,
                  "chase: pursuers head for the evader, which flees its nearest pursuer within the arena; "
                  "random: uniform commands in [-1, 1]^2 (default chase)")
      ->check(CLI::IsMember({"chase", "random"}));
  sim->add_option("--json", sim_opt.json_path, "Also write the summary as JSON to FILE ('-': stdout)")
      ->type_name("FILE");

  TrainOptions train_opt;
  int64_t train_episodes = 0;
  CLI::App* train = app.add_subcommand(
      "train",
      "Train the pursuers and the evader (MADDPG) into a run directory, then evaluate the policy");
  train->footer(
      "The run directory holds config.toml (the effective config), run.json (config, seeds, versions, machine), "
      "metrics.csv (one row per episode), checkpoint.safetensors, policy.safetensors and eval.json. "
      "SIGINT/SIGTERM stop after the current episode, write the checkpoint and the policy and exit 130/143; "
      "--resume --out DIR continues.");
  train->add_option("config", train_opt.config_path,
                    "TOML config file ([world], [train], [eval] tables); defaults if omitted (with --resume: "
                    "DIR/config.toml)")
      ->type_name("CONFIG.toml");
  train->add_option("--set", train_opt.overrides, "Override a config key, e.g. --set train.episodes=200 (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  train->add_option("--out", train_opt.out_dir, "Run directory (default runs/<config stem>-<UTC time>)")
      ->type_name("DIR");
  train->add_flag("--resume", train_opt.resume,
                  "Continue the run in --out DIR from its checkpoint up to train.episodes episodes");
  CLI::Option* train_episodes_opt =
      train->add_option("--episodes", train_episodes, "Total episodes of the run (overrides train.episodes)")
          ->type_name("N")
          ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));

  EvalOptions eval_opt;
  int64_t eval_episodes = 0;
  uint64_t eval_seed = 0;
  std::string eval_seed_text;
  CLI::App* eval = app.add_subcommand(
      "eval", "Evaluate a policy on fixed seeds: min / ave / max distance to the target, capture rate (Table II)");
  eval->add_option("policy", eval_opt.path, "A run directory (its policy.safetensors), a policy or a checkpoint file")
      ->type_name("RUN_DIR|POLICY")
      ->required();
  CLI::Option* eval_episodes_opt =
      eval->add_option("--episodes", eval_episodes, "Evaluation episodes (default: the run's eval.episodes, else 100)")
          ->type_name("N")
          ->check(CLI::Range(int64_t{1}, int64_t{100000000}));
  eval->add_option("--seed", eval_seed_text, "Episode k is reset with seed S + k (default: the run's eval.seed, else 12345)")
      ->type_name("S")
      ->check(seed_validator(eval_seed));
  eval->add_option("--json", eval_opt.json_path, "Where to write the JSON report (default: eval.json next to the policy; '-': stdout)")
      ->type_name("FILE");

  RenderOptions render_opt;
  uint64_t render_seed = 0;
  std::string render_seed_text;
  CLI::App* render = app.add_subcommand(
      "render", "Roll out one evaluation episode of a policy and draw it: final-state snapshot, trajectories or video");
  render->add_option("policy", render_opt.path, "A run directory (its policy.safetensors), a policy or a checkpoint file")
      ->type_name("RUN_DIR|POLICY")
      ->required();
  render->add_option("--seed", render_seed_text,
                     "The episode's reset seed (default: the run's eval.seed, i.e. its evaluation episode 0, else 12345)")
      ->type_name("S")
      ->check(seed_validator(render_seed));
  render->add_option("--out", render_opt.out,
                     "Output file: .png for a snapshot or trajectory, .mp4 or .avi for a video (default "
                     "RUN_DIR/render-<what>-seed<S>.png|.mp4)")
      ->type_name("FILE");
  render->add_option("--what", render_opt.what,
                     "snapshot: the final state with network edges; trajectory: every agent's path; video: one frame "
                     "per step (MP4 where OpenCV's FFmpeg backend can, else Motion-JPEG AVI). Default: from --out's "
                     "extension, else snapshot")
      ->check(CLI::IsMember({"snapshot", "trajectory", "video"}));
  render->add_option("--size", render_opt.size_px, "Image size in pixels, square (default 800)")
      ->check(CLI::Range(int32_t{16}, int32_t{8192}));
  render->add_option("--fps", render_opt.fps, "Video frames per second (default 10: the world's real time at dt = 0.1 s)")
      ->check(CLI::Range(0.1, 1000.0));

  BenchOptions bench_opt;
  CLI::App* bench = app.add_subcommand("bench", "Time env steps per second through the C ABI (printed, not asserted)");
  bench->add_flag("--quick", bench_opt.quick, "Short runs (0.2 s per figure)");

  CLI::App* version = app.add_subcommand("version", "Print the library and ABI versions");
#ifdef DENER_CLI_WITH_DDS
  const auto run_dds_command = add_dds_commands(app);  // deploy, simproxy (dds_commands.cpp)
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);  // --help
    std::fprintf(stderr, "dener: error: %s\nRun 'dener --help' for usage.\n", e.what());
    return 2;
  }

  if (*sim) {
    if (!seed_text.empty()) sim_opt.seed = seed;
    return run_sim(sim_opt);
  }
  if (*train) {
    if (train_episodes_opt->count() > 0) train_opt.episodes = train_episodes;
    train_opt.argv.assign(argv, argv + argc);
    return run_train(train_opt);
  }
  if (*eval) {
    if (eval_episodes_opt->count() > 0) eval_opt.episodes = eval_episodes;
    if (!eval_seed_text.empty()) eval_opt.seed = eval_seed;
    return run_eval(eval_opt);
  }
  if (*render) {
    if (!render_seed_text.empty()) render_opt.seed = render_seed;
    return run_render(render_opt);
  }
  if (*bench) return run_bench(bench_opt);
  if (*version) return run_version();
#ifdef DENER_CLI_WITH_DDS
  if (const std::optional<int> rc = run_dds_command()) return *rc;
#endif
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
