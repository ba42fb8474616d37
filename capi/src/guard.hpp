// libdener's side of the C boundary (dener/boundary/boundary.hpp is the machinery the three
// libraries share): its last error, and guard(), which also turns dener::core::Error into its
// status. Nothing escapes to C.
#pragma once

#include <utility>

#include "dener/boundary/boundary.hpp"
#include "dener/core/error.hpp"
#include "dener/dener.h"

namespace dener::capi {

// The C ABI layer is a thin shell over core; its internal code names core's types directly.
using namespace ::dener::core;

using boundary::known_size;
using boundary::output_size;
using boundary::read_sized;
using boundary::require_capacity;
using boundary::require_not_null;
using boundary::write_sized;

struct LastErrorTag {};
using LastError = boundary::LastError<LastErrorTag>;  // dener_last_error()

// core reports with dener::core::Error, whose codes are dener_status values.
struct CoreErrors {
  boundary::Failure operator()() const {
    try {
      throw;
    } catch (const dener::core::Error& e) {
      return {static_cast<dener_status>(e.code()), e.what()};
    }
  }
};

template <class F>
dener_status guard(const char* function, F&& body) noexcept {
  return boundary::guard<LastError>(function, std::forward<F>(body), CoreErrors{});
}

}  // namespace dener::capi
