#include "dener/core/run/run_config.hpp"

namespace dener::core::run {

void validate(const RunConfig& c) {
  static constexpr const char* kWhat = "run config";
  DENER_RUN_FIELDS(DENER_FIELD_CHECK)
}

TableKey table_key(std::string_view field) {
  constexpr std::string_view kEval = "eval_";
  if (field.substr(0, kEval.size()) == kEval) return {"eval", field.substr(kEval.size())};
  return {"train", field};
}

}  // namespace dener::core::run
