// A sweep: a base run config, axes (config keys, each with a list of values; every combination
// is a point) and overrides applied to every point, read from a TOML spec:
//
//   base = "quick_knn.toml"            # a run config; relative paths are the spec's folder's
//   [axes]                             # key = [values]: the keys of `--set`, in the file's order
//   "world.protocol" = ["none", "cr", "knn"]
//   "train.seed" = [0, 1, 2]
//   [set]                              # key = value, applied to every point before its axes
//   "train.episodes" = 300
//
// Keys may be quoted ("world.protocol") or dotted (world.protocol); the last axis varies
// fastest. A grouped axis sets several keys per value, each value a table with an optional
// name (the arena of the paper's tables is a size, an episode length and a coverage range):
//   arena = [{ name = "2m", "world.arena_half_size" = 1.0, "world.episode_length" = 25 },
//            { name = "10m", "world.arena_half_size" = 5.0, "world.episode_length" = 125 }] Every point's config is built and validated when the spec is read, so a bad key or
// value fails before anything runs, naming the point.
#pragma once

#include <string>
#include <vector>

namespace dener_cli {

struct SweepPoint {
  int64_t index = 0;
  std::string name;                    // "protocol=none seed=0": the axes' last key parts
  std::string dir;                     // relative to the sweep directory: points/000-protocol-none_seed-0
  std::vector<std::string> values;     // the axes' values as TOML text (a grouped axis: the name)
  std::vector<std::string> overrides;  // "key=value" for apply_override: [set], then the axes
};

struct SweepSpec {
  std::string spec_path;  // absolute
  std::string base;       // absolute path of the base config
  std::vector<std::string> axis_keys;                  // a config key, or a grouped axis's label
  std::vector<std::vector<std::string>> axis_values;   // TOML text (a grouped axis: the names)
  std::vector<std::string> set;                        // "key=value"
  std::vector<SweepPoint> points;
};

// Reads, expands and validates a spec. Throws UsageError ("sweep spec: FILE:LINE:COL: ...").
SweepSpec read_sweep_spec(const std::string& path);

}  // namespace dener_cli
