// Every field of a config struct, one at a time, in its table's order: the writers of text
// formats (run.json, config.toml, eval.json's world) visit a config through this instead of
// naming its fields.
#pragma once

#include "dener/core/config.hpp"
#include "dener/core/learn/trainer_config.hpp"
#include "dener/core/run/run_config.hpp"

// f(name, value, names) for one row, inside a function with the config as `c`.
#define DENER_FIELD_VISIT(type, name, def, lo, hi, range, names, doc) f(#name, c.name, ::dener::core::Names(names));

namespace dener::core {

template <class F>
void visit_fields(const WorldConfig& c, F&& f) {
  DENER_WORLD_FIELDS(DENER_FIELD_VISIT)
}

template <class F>
void visit_fields(const learn::TrainerConfig& c, F&& f) {
  using namespace learn;  // the table's enum names
  DENER_TRAINER_FIELDS(DENER_FIELD_VISIT)
}

template <class F>
void visit_fields(const run::RunConfig& c, F&& f) {
  DENER_RUN_FIELDS(DENER_FIELD_VISIT)
}

}  // namespace dener::core
