#include "dener/core/config.hpp"

namespace dener::core {

void validate(const WorldConfig& c) {
  static constexpr const char* kWhat = "world config";
  DENER_WORLD_FIELDS(DENER_FIELD_CHECK)
}

}  // namespace dener::core
