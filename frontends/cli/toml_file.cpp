#include "toml_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>

#include "errors.hpp"
#include "toml_guard.hpp"

namespace dener_cli {
namespace {

constexpr size_t kMaxTomlBytes = size_t{16} << 20;

}  // namespace

std::string toml_where(const std::string& origin, const toml::source_region& src) {
  if (src.begin.line == 0) return origin;
  return origin + ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column);
}

toml::table read_toml_file(const std::string& path, const std::string& what) {
  auto fail = [&](const std::string& at, const std::string& msg) { throw UsageError(what + ": " + at + ": " + msg); };
  // toml++ reads whatever it opens: a directory read as an empty document (`dener train DIR`
  // started a default run of 60,000 episodes) and a FIFO blocks the open. Only a regular file
  // is read; a missing one is left to the open's message.
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    fail(path, std::filesystem::is_directory(st) ? "is a directory, not a " + what + " file" : "is not a regular file");
  // The whole text: toml++ is given text the guard has checked, never the file.
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::string text;
  char buf[1 << 16];
  while (f.read(buf, sizeof buf) || f.gcount() > 0) {
    text.append(buf, static_cast<size_t>(f.gcount()));
    if (text.size() > kMaxTomlBytes)
      fail(path, "is larger than " + std::to_string(kMaxTomlBytes >> 20) + " MiB: not a " + what + " file");
  }
  if (f.bad()) fail(path, std::string("cannot read: ") + std::strerror(errno));
  if (const std::optional<TomlGuardError> bad = toml_guard(text))
    fail(path + ":" + std::to_string(bad->line) + ":" + std::to_string(bad->column), bad->what);
  try {
    return toml::parse(std::string_view(text), std::string_view(path));
  } catch (const toml::parse_error& e) {
    fail(toml_where(path, e.source()), std::string(e.description()));
  }
  return {};
}

}  // namespace dener_cli
