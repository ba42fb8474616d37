// A run's configuration: how long it trains, how often it checkpoints and how it is evaluated
// at the end. DENER_RUN_FIELDS is the one description of every field (see field.hpp for its
// columns); the fields' meaning is documented at dener_run_config in dener.h.
//
// Config files and run.json put these fields in two tables by a naming rule that dener.h
// documents: a field named eval_<key> is the [eval] table's <key> (eval_episodes is
// eval.episodes), every other one is a [train] key (train.episodes).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "dener/core/field.hpp"

namespace dener::core::run {

// clang-format off
#define DENER_RUN_FIELDS(X) \
  X(int64_t, episodes, 60000, 1, double(int64_t{1} << 40), closed, kNoNames, "total episodes of the run (over all worlds)") \
  X(int64_t, checkpoint_every, 1000, 0, double(int64_t{1} << 40), closed, kNoNames, "episodes between checkpoints (0 = only at the end)") \
  X(int64_t, eval_episodes, 100, 0, 100000000, closed, kNoNames, "evaluation episodes after training (0 = none)") \
  X(uint64_t, eval_seed, 12345, 0, 0, any, kNoNames, "evaluation episode k starts from eval_seed + k")
// clang-format on

struct RunConfig {
  DENER_RUN_FIELDS(DENER_FIELD_MEMBER)
};

// Throws dener::core::Error(invalid_argument) naming the first offending field.
void validate(const RunConfig& cfg);

// The table and key of a run field in config files and run.json: ("eval", "episodes") for
// eval_episodes, ("train", "checkpoint_every") for checkpoint_every.
struct TableKey {
  std::string_view table;
  std::string_view key;
};
TableKey table_key(std::string_view field);

}  // namespace dener::core::run
