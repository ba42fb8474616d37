#include "toml_guard.hpp"

#include <cstdint>
#include <cstdio>

namespace dener_cli {
namespace {

// The length of the UTF-8 sequence at s[i], or 0 if it is not valid UTF-8 (RFC 3629: no
// overlong forms, no surrogates U+D800..U+DFFF, nothing above U+10FFFF).
size_t utf8_length(std::string_view s, size_t i, uint32_t& code_point) {
  const auto at = [&](size_t k) { return static_cast<uint8_t>(s[k]); };
  const uint8_t b0 = at(i);
  if (b0 < 0x80) {
    code_point = b0;
    return 1;
  }
  size_t n = 0;
  uint8_t lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    n = 2;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    n = 3;
    if (b0 == 0xE0) lo = 0xA0;  // overlong
    if (b0 == 0xED) hi = 0x9F;  // surrogates
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    n = 4;
    if (b0 == 0xF0) lo = 0x90;  // overlong
    if (b0 == 0xF4) hi = 0x8F;  // above U+10FFFF
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  uint32_t cp = b0 & (0xFFu >> (n + 1));
  for (size_t k = 1; k < n; ++k) {
    const uint8_t b = at(i + k);
    if (k == 1 ? (b < lo || b > hi) : (b < 0x80 || b > 0xBF)) return 0;
    cp = (cp << 6) | (b & 0x3Fu);
  }
  code_point = cp;
  return n;
}

enum class In { value, comment, basic, literal, ml_basic, ml_literal };

bool starts(std::string_view s, size_t i, std::string_view what) { return s.substr(i, what.size()) == what; }

// Whether s[i] begins a token: where a TOML string can start (a key, a value, an array or
// inline-table element, a dotted key's part).
bool starts_token(std::string_view s, size_t i) {
  if (i == 0) return true;
  const char p = s[i - 1];
  return p == ' ' || p == '\t' || p == '\n' || p == '\r' || p == '=' || p == '[' || p == '{' || p == ',' || p == '.';
}

std::string code_point_name(uint32_t cp) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "U+%04X", static_cast<unsigned>(cp));
  return buf;
}

}  // namespace

std::optional<TomlGuardError> toml_guard(std::string_view text) {
  In in = In::value;
  size_t line = 1, column = 1;
  for (size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (c == '\0') return TomlGuardError{line, column, "a NUL byte (TOML allows none)"};
    uint32_t cp = 0;
    const size_t n = utf8_length(text, i, cp);
    if (n == 0) return TomlGuardError{line, column, "invalid UTF-8 (TOML files are UTF-8)"};
    if (n > 1 && in == In::value)
      return TomlGuardError{line, column,
                            "the non-ASCII character " + code_point_name(cp) +
                                " outside a string or comment (TOML allows non-ASCII only in strings and comments)"};
    size_t step = n;
    switch (in) {
      case In::value:
        if (c == '#') {
          in = In::comment;
        } else if ((c == '"' || c == '\'') && starts_token(text, i)) {
          if (starts(text, i, "\"\"\"")) in = In::ml_basic, step = 3;
          else if (c == '"') in = In::basic;
          else if (starts(text, i, "'''")) in = In::ml_literal, step = 3;
          else in = In::literal;
        }
        // A quote inside a token (`x = 0"kn...`) opens no string: toml++ reads it as part of a
        // bad value and, on a non-ASCII character there, reaches the same TOML_UNREACHABLE.
        break;
      case In::comment:
        if (c == '\n') in = In::value;
        break;
      case In::basic:  // one line; an escape hides the next character, e.g. \"
        if (c == '\\' && i + 1 < text.size() && static_cast<uint8_t>(text[i + 1]) < 0x80 && text[i + 1] != '\n' &&
            text[i + 1] != '\0')
          step = 2;
        else if (c == '"' || c == '\n') in = In::value;
        break;
      case In::literal:  // one line, no escapes
        if (c == '\'' || c == '\n') in = In::value;
        break;
      case In::ml_basic:
        if (c == '\\' && i + 1 < text.size() && static_cast<uint8_t>(text[i + 1]) < 0x80 && text[i + 1] != '\n' &&
            text[i + 1] != '\0')
          step = 2;
        else if (starts(text, i, "\"\"\"")) in = In::value, step = 3;
        break;
      case In::ml_literal:
        if (starts(text, i, "'''")) in = In::value, step = 3;
        break;
    }
    // Line and column of the next character: every step here is ASCII except one code point.
    for (size_t k = i; k < i + step; ++k) {
      if (text[k] == '\n') {
        ++line;
        column = 1;
      } else if ((static_cast<uint8_t>(text[k]) & 0xC0) != 0x80) {
        ++column;
      }
    }
    i += step;
  }
  return std::nullopt;
}

}  // namespace dener_cli
