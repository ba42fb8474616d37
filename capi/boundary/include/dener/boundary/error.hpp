// The exception an entry point's checks throw: a dener_status and the message (without the
// function name, which guard() puts in front).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

#include "dener/dener.h"

namespace dener::boundary {

class Error : public std::runtime_error {
 public:
  Error(dener_status status, const std::string& message) : std::runtime_error(message), status_(status) {}
  dener_status status() const noexcept { return status_; }

 private:
  dener_status status_;
};

[[noreturn]] inline void fail(dener_status status, const std::string& message) { throw Error(status, message); }

inline void require_not_null(const void* p, const char* name) {
  if (!p) fail(DENER_ERR_NULL_POINTER, std::string(name) + " is NULL");
}

// A caller's buffer must hold at least `needed` elements.
inline void require_capacity(size_t have, size_t needed, const char* name) {
  if (have < needed)
    fail(DENER_ERR_BUFFER_TOO_SMALL,
         std::string(name) + " holds " + std::to_string(have) + " elements, needs " + std::to_string(needed));
}

}  // namespace dener::boundary
