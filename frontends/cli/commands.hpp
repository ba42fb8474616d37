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

struct BenchOptions {
  bool quick = false;
};
int run_bench(const BenchOptions& opt);

int run_version();

}  // namespace dener_cli
