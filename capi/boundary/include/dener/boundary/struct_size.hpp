// The struct_size rule, the same for every struct of every library: a struct that begins with
// uint32_t struct_size is accepted at the sizes its library has published, the first one
// (`first_size`) and today's (sizeof(T)), and at no other size; the library reads and writes
// only the bytes the caller's size covers, so fields appended later keep their defaults for a
// caller compiled against an older header. A struct that grows a second time needs the sizes
// in between listed in known_size.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "dener/boundary/error.hpp"
#include "dener/dener.h"

namespace dener::boundary {

template <class T>
constexpr bool known_size(size_t size, size_t first_size) noexcept {
  return size == first_size || size == sizeof(T);
}

// Throws DENER_ERR_STRUCT_SIZE unless known_size. what names the size ("cfg->struct_size");
// hint (may be "") is appended to the message.
template <class T>
void require_known_size(size_t size, size_t first_size, const std::string& what, const char* hint) {
  if (!known_size<T>(size, first_size))
    fail(DENER_ERR_STRUCT_SIZE, what + " = " + std::to_string(size) + " is not a size this library knows (expected " +
                                    std::to_string(sizeof(T)) + ")" + hint);
}

// Reads a struct the caller filled (name: the argument, "cfg"): fields past its struct_size keep
// the values of base (the defaults). The copy's struct_size is the caller's.
template <class T>
T read_sized(const T* user, size_t first_size, const T& base, const char* name) {
  require_not_null(user, name);
  const uint32_t size = user->struct_size;
  require_known_size<T>(size, first_size, std::string(name) + "->struct_size",
                        "; fill it with the matching _default() call");
  T out = base;
  std::memcpy(static_cast<void*>(&out), user, size);
  return out;
}

// Checks an output struct's struct_size (set by the caller); returns how many bytes to write.
template <class T>
size_t output_size(const T* user, size_t first_size, const char* name) {
  require_not_null(user, name);
  const uint32_t size = user->struct_size;
  require_known_size<T>(size, first_size, std::string(name) + "->struct_size", "");
  return size;
}

// Writes the first `size` bytes of value (a size output_size or known_size accepted), with
// struct_size = size.
template <class T>
void write_sized(T* user, const T& value, size_t size) {
  T tmp = value;
  tmp.struct_size = static_cast<uint32_t>(size);
  std::memcpy(static_cast<void*>(user), &tmp, size);
}

// The *_default(out, struct_size) calls: struct_size is the caller's sizeof, checked like any
// other; name is the pointer argument ("cfg", "opts").
template <class T>
void write_default(T* out, const char* name, size_t struct_size, size_t first_size, const T& defaults) {
  require_not_null(out, name);
  require_known_size<T>(struct_size, first_size, "struct_size", "");
  write_sized(out, defaults, struct_size);
}

}  // namespace dener::boundary
