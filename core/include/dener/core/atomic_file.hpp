// Atomic file replacement: write everything to a temporary file next to the target, flush and
// fsync it, rename it over the target, then fsync the directory. Readers (and a crash at any
// point) see either the previous file or the complete new one, never a torn mix.
//
// The temporary file is `<path>.tmp.<pid>.<n>` (n counts the calls in this process, so two
// threads replacing the same path never share a temporary file). On every failure the
// temporary file is removed and the target is left as it was.
#pragma once

#include <cstddef>
#include <cstdio>
#include <functional>
#include <span>
#include <string>
#include <string_view>

namespace dener::core {

// Calls `write` with the temporary file open for binary writing ("wb"), then commits it.
// `write` writes with fwrite/fputs/fprintf and must not close the stream; it need not check
// each call's result: a stream error (ferror) fails the commit. An exception thrown by `write`
// propagates unchanged after the temporary file is removed.
// Throws Error(Errc::io, "<path>: ...: <strerror>") when the temporary file cannot be created,
// written, flushed, fsynced, closed or renamed, or the directory cannot be fsynced (the new file
// is then already in place; file systems that cannot fsync a directory, EINVAL, are accepted).
// Errc::invalid_argument for an empty path.
void write_file_atomic(const std::string& path, const std::function<void(std::FILE*)>& write);

// The same, for content already in memory.
void write_file_atomic(const std::string& path, std::span<const std::byte> bytes);
void write_file_atomic(const std::string& path, std::string_view text);

// Removes the temporary files (`<name>.tmp.<pid>.<n>`) that writers killed mid-write (kill -9,
// a crash) left in `dir`: every checkpoint interrupted that way left one behind forever. A file
// whose pid is this process or another live one is kept, as it may be being written right now.
// Returns how many were removed; a missing directory, or a file that cannot be removed, is
// skipped (this is housekeeping, never a reason to fail the caller).
size_t remove_stale_temp_files(const std::string& dir);

}  // namespace dener::core
