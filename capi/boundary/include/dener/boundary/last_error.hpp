// The calling thread's last-error message of one library. Tag tells the libraries apart: each
// declares its own tag type, so libdener, libdener_render and libdener_dds each have their own
// storage and a failing call of one never changes another's dener_*_last_error().
#pragma once

#include <string>

#include "dener/dener.h"

namespace dener::boundary {

template <class Tag>
class LastError {
 public:
  // The message of the last failed call on this thread, "" after a success. Never NULL; valid
  // until the library's next call on this thread.
  static const char* get() noexcept { return message().c_str(); }

  static void clear() noexcept { message().clear(); }

  // Records "function: what" and returns status. Out of memory while recording it: the message
  // is left empty, the status is still returned.
  static dener_status set(dener_status status, const char* function, const std::string& what) noexcept {
    std::string& m = message();
    try {
      m.assign(function);
      m += ": ";
      m += what;
    } catch (...) {
      m.clear();
    }
    return status;
  }

 private:
  static std::string& message() noexcept {
    static thread_local std::string m;
    return m;
  }
};

}  // namespace dener::boundary
