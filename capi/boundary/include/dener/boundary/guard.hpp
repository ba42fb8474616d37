// guard(): runs an entry point's body so that nothing throws across the C boundary. Every
// exception becomes a dener_status and the library's last error "function: message".
#pragma once

#include <exception>
#include <new>
#include <string>
#include <utility>

#include "dener/boundary/error.hpp"
#include "dener/dener.h"

namespace dener::boundary {

// What a caught exception becomes.
struct Failure {
  dener_status status;
  std::string message;  // without the function name
};

// The translate hook of guard(): called inside the handler of the exception guard() caught, it
// rethrows it (`throw;`), catches the types its library adds and returns their Failure; any
// other exception leaves it and meets guard()'s own handlers. This one adds nothing.
struct NoTranslation {
  [[noreturn]] Failure operator()() const { throw; }
};

// The Failure of the exception being handled: translate's types first, then Error,
// std::bad_alloc, any std::exception, anything else. Must be called from inside a handler.
template <class Translate>
Failure current_failure(const Translate& translate) noexcept {
  try {
    try {
      return translate();
    } catch (const Error& e) {
      return {e.status(), e.what()};
    } catch (const std::bad_alloc&) {
      return {DENER_ERR_OUT_OF_MEMORY, "out of memory"};
    } catch (const std::exception& e) {
      return {DENER_ERR_INTERNAL, std::string("internal error: ") + e.what()};
    } catch (...) {
      return {DENER_ERR_INTERNAL, "internal error (unknown exception)"};
    }
  } catch (...) {
    // Describing it threw (no memory for the message): keep the status at least.
    return {DENER_ERR_OUT_OF_MEMORY, std::string()};
  }
}

// Clears Last, runs body and returns DENER_OK, or the status of what body threw with Last set
// to "function: message". Last is a LastError<Tag>; function is the entry point's __func__.
template <class Last, class Body, class Translate = NoTranslation>
dener_status guard(const char* function, Body&& body, const Translate& translate = Translate{}) noexcept {
  Last::clear();
  try {
    std::forward<Body>(body)();
    return DENER_OK;
  } catch (...) {
    Failure f = current_failure(translate);
    return Last::set(f.status, function, f.message);
  }
}

}  // namespace dener::boundary
