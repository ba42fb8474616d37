#include "kill_point.hpp"

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <string>

namespace dener::core {
namespace {

struct Target {
  std::string point;  // empty: no kill point armed
  long at = 0;
  std::atomic<long> hits{0};

  Target() {
    const char* v = std::getenv("DENER_TEST_KILL_AT");
    const char* colon = v ? std::strrchr(v, ':') : nullptr;
    if (!colon) return;
    point.assign(v, colon);
    at = std::strtol(colon + 1, nullptr, 10);
  }
};

Target& target() {
  static Target t;
  return t;
}

}  // namespace

void kill_point(const char* name) {
  Target& t = target();
  if (t.point.empty() || t.point != name) return;
  if (++t.hits == t.at) std::raise(SIGKILL);
}

}  // namespace dener::core
