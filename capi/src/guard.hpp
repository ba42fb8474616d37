// The boundary between C and C++: every entry point runs its body inside guard(), which turns
// any exception into a dener_status and a thread-local message. Nothing escapes to C.
#pragma once

#include <cstddef>
#include <cstring>
#include <new>
#include <string>

#include "dener/core/error.hpp"
#include "dener/dener.h"

namespace dener::capi {

// The C ABI layer is a thin shell over core; its internal code names core's types directly.
using namespace ::dener::core;

// Sets the calling thread's last error and returns status.
dener_status set_error(dener_status status, const std::string& message);
void clear_error();
const char* last_error_cstr();

template <class F>
dener_status guard(const char* function, F&& body) noexcept {
  try {
    clear_error();
    body();
    return DENER_OK;
  } catch (const dener::core::Error& e) {
    return set_error(static_cast<dener_status>(e.code()), std::string(function) + ": " + e.what());
  } catch (const std::bad_alloc&) {
    return set_error(DENER_ERR_OUT_OF_MEMORY, std::string(function) + ": out of memory");
  } catch (const std::exception& e) {
    return set_error(DENER_ERR_INTERNAL, std::string(function) + ": internal error: " + e.what());
  } catch (...) {
    return set_error(DENER_ERR_INTERNAL, std::string(function) + ": internal error (unknown exception)");
  }
}

inline void require_not_null(const void* p, const char* name) {
  if (!p) dener::core::fail(dener::core::Errc::null_pointer, std::string(name) + " is NULL");
}

// A caller buffer must hold at least `needed` elements.
inline void require_capacity(size_t have, size_t needed, const char* name) {
  if (have < needed)
    dener::core::fail(dener::core::Errc::buffer_too_small, std::string(name) + " holds " + std::to_string(have) +
                                                   " elements, needs " + std::to_string(needed));
}

// The struct sizes this library knows: the first published one (`min_size`) and today's. A
// struct that grows a second time will need the sizes in between listed here.
template <class T>
bool known_size(size_t size, size_t min_size) {
  return size == min_size || size == sizeof(T);
}

// Reads a struct_size-first struct the caller filled. The sizes of known_size are accepted;
// fields past the caller's size keep the values `base` has (the defaults).
template <class T>
T read_sized(const T* user, size_t min_size, const T& base, const char* name) {
  require_not_null(user, name);
  const uint32_t size = user->struct_size;
  if (!known_size<T>(size, min_size))
    dener::core::fail(dener::core::Errc::struct_size, std::string(name) + "->struct_size = " + std::to_string(size) +
                                              " is not a size this library knows (expected " +
                                              std::to_string(sizeof(T)) +
                                              "); fill it with the matching _default() call");
  T out = base;
  std::memcpy(static_cast<void*>(&out), user, size);
  return out;
}

// Checks an output struct's struct_size the same way; returns how many bytes to write.
template <class T>
size_t output_size(const T* user, size_t min_size, const char* name) {
  require_not_null(user, name);
  const uint32_t size = user->struct_size;
  if (!known_size<T>(size, min_size))
    dener::core::fail(dener::core::Errc::struct_size, std::string(name) + "->struct_size = " + std::to_string(size) +
                                              " is not a size this library knows (expected " +
                                              std::to_string(sizeof(T)) + ")");
  return size;
}

template <class T>
void write_sized(T* user, const T& value, size_t size) {
  T tmp = value;
  tmp.struct_size = static_cast<uint32_t>(size);
  std::memcpy(static_cast<void*>(user), &tmp, size);
}

}  // namespace dener::capi
