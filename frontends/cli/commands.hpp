// The dener program's subcommands. Each returns the process exit status and throws
// UsageError (exit 2) or RuntimeError (exit 1) from capi.hpp on failure.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dener_cli {

struct SimOptions {
  std::string config_path;              // empty: the library's defaults
  std::vector<std::string> overrides;   // --set key=value, applied after the file, in order
  int64_t episodes = 3;
  std::optional<uint64_t> seed;         // overrides world.seed; also seeds the random policy
  std::string policy = "chase";         // "chase" | "random"
  std::string json_path;                // empty: no JSON; "-": standard output
};
int run_sim(const SimOptions& opt);

struct TrainOptions {
  std::string config_path;             // empty: the library's defaults (or, with --resume, DIR/config.toml)
  std::vector<std::string> overrides;  // --set key=value, applied after the file, in order
  std::string out_dir;                 // empty: runs/<config stem>-<UTC timestamp>
  bool resume = false;                 // continue the run in out_dir from its checkpoint
  std::optional<int64_t> episodes;     // overrides train.episodes (the run's total)
  std::vector<std::string> argv;       // the command line, for run.json
};
int run_train(const TrainOptions& opt);

struct EvalOptions {
  std::string path;                 // a run directory, a policy file or a checkpoint
  std::optional<int64_t> episodes;  // default: the run's eval.episodes, else 100
  std::optional<uint64_t> seed;     // default: the run's eval.seed, else 12345
  std::string json_path;            // empty: eval.json next to the policy; "-": standard output
};
int run_eval(const EvalOptions& opt);

struct BenchOptions {
  bool quick = false;
};
int run_bench(const BenchOptions& opt);

int run_version();

}  // namespace dener_cli
