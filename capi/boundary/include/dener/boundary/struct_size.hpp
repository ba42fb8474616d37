// The struct_size rule, the same for every struct of every library: a struct that begins with
// uint32_t struct_size is accepted at the sizes its library has published, the first one, the
// one in between for a struct that grew twice (EarlierSizes), and today's (sizeof(T)), and at
// no other size; the library reads and writes only the bytes the caller's size covers, so
// fields appended later keep their defaults for a caller compiled against an older header.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "dener/boundary/error.hpp"
#include "dener/dener.h"

namespace dener::boundary {

// The sizes a struct was published at before today's: its first one and, for a struct that
// grew twice, the one in between (0: none). A plain size converts to it.
struct EarlierSizes {
  constexpr EarlierSizes(size_t first_size, size_t between_size = 0) noexcept  // NOLINT: implicit
      : first(first_size), between(between_size) {}
  size_t first, between;
};

template <class T>
constexpr bool known_size(size_t size, EarlierSizes earlier) noexcept {
  return size == earlier.first || (earlier.between != 0 && size == earlier.between) || size == sizeof(T);
}

// Throws DENER_ERR_STRUCT_SIZE unless known_size. what names the size ("cfg->struct_size");
// hint (may be "") is appended to the message.
template <class T>
void require_known_size(size_t size, EarlierSizes earlier, const std::string& what, const char* hint) {
  if (!known_size<T>(size, earlier))
    fail(DENER_ERR_STRUCT_SIZE, what + " = " + std::to_string(size) + " is not a size this library knows (expected " +
                                    std::to_string(sizeof(T)) + ")" + hint);
}

// Reads a struct the caller filled (name: the argument, "cfg"): fields past its struct_size keep
// the values of base (the defaults). The copy's struct_size is the caller's.
template <class T>
T read_sized(const T* user, EarlierSizes earlier, const T& base, const char* name) {
  require_not_null(user, name);
  const uint32_t size = user->struct_size;
  require_known_size<T>(size, earlier, std::string(name) + "->struct_size",
                        "; fill it with the matching _default() call");
  T out = base;
  std::memcpy(static_cast<void*>(&out), user, size);
  return out;
}

// Checks an output struct's struct_size (set by the caller); returns how many bytes to write.
template <class T>
size_t output_size(const T* user, EarlierSizes earlier, const char* name) {
  require_not_null(user, name);
  const uint32_t size = user->struct_size;
  require_known_size<T>(size, earlier, std::string(name) + "->struct_size", "");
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
void write_default(T* out, const char* name, size_t struct_size, EarlierSizes earlier, const T& defaults) {
  require_not_null(out, name);
  require_known_size<T>(struct_size, earlier, "struct_size", "");
  write_sized(out, defaults, struct_size);
}

}  // namespace dener::boundary
