// Errors thrown inside core. The C ABI catches them and turns them into a dener_status and a
// message; nothing in core aborts on bad input.
#pragma once

#include <stdexcept>
#include <string>

namespace dener::core {

enum class Errc {
  invalid_argument = -1,
  null_pointer = -2,
  buffer_too_small = -3,
  struct_size = -4,
  out_of_memory = -5,
  io = -6,
  format = -7,
  state = -8,
  internal = -9,
};

class Error : public std::runtime_error {
 public:
  Error(Errc code, const std::string& message) : std::runtime_error(message), code_(code) {}
  Errc code() const noexcept { return code_; }

 private:
  Errc code_;
};

[[noreturn]] inline void fail(Errc code, const std::string& message) { throw Error(code, message); }
[[noreturn]] inline void invalid(const std::string& message) {
  throw Error(Errc::invalid_argument, message);
}

}  // namespace dener::core
