// What Debian's toml++ 3.3.0 must not be given, checked before it sees a config's text.
//
// toml++ 3.3.0 reaches TOML_UNREACHABLE (undefined behaviour) on a non-ASCII character right
// after a value (`n_pursuers = 3í`: upstream marzer/tomlplusplus issues #190 and #295, fixed in
// 3.4 by PR #305), and with its assertions on a NUL byte in a table header aborts. TOML 1.0
// allows non-ASCII characters only inside strings and comments, and no NUL byte anywhere, so the
// guard refuses, with the line and column: any NUL byte, any invalid UTF-8 (overlong forms,
// surrogates, code points above U+10FFFF, truncated sequences), and a non-ASCII character outside
// a string or comment. Everything it lets through is text toml++ parses without reaching the bug.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace dener_cli {

struct TomlGuardError {
  size_t line = 1;    // 1-based
  size_t column = 1;  // 1-based, in characters (code points) of the line
  std::string what;
};

// nullopt when toml++ may parse `text`; otherwise the first reason it may not.
std::optional<TomlGuardError> toml_guard(std::string_view text);

}  // namespace dener_cli
