// The TOML guard (frontends/cli/toml_guard.hpp) against hand-made inputs: what TOML 1.0 forbids
// is refused with its position, what it allows (non-ASCII in strings and comments) passes.
#include "toml_guard.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using dener_cli::toml_guard;

void expect_refused(const std::string& text, size_t line, size_t column, const std::string& what) {
  const auto e = toml_guard(text);
  ASSERT_TRUE(e.has_value()) << text;
  EXPECT_EQ(e->line, line) << text;
  EXPECT_EQ(e->column, column) << text;
  EXPECT_NE(e->what.find(what), std::string::npos) << e->what;
}

TEST(TomlGuard, NonAsciiAfterAValueIsRefused) {
  expect_refused("n_pursuers = 3\xc3\xad\n", 1, 15, "U+00ED outside a string or comment");
  expect_refused("[world]\nx = 1.5\xe2\x86\x92\n", 2, 8, "U+2192");
  expect_refused("a = [1, 2]\xf0\x9f\x9a\x81", 1, 11, "U+1F681");
  expect_refused("\xc3\xa9 = 1\n", 1, 1, "U+00E9");  // bare keys are ASCII
}

TEST(TomlGuard, NonAsciiInStringsAndCommentsPasses) {
  EXPECT_FALSE(toml_guard("# Z\xc3\xbcrich \xe2\x86\x92\nn = 3 # f\xc3\xbcnf\n"));
  EXPECT_FALSE(toml_guard("s = \"kn\xc5\x84\"\nt = 'caf\xc3\xa9'\n\"\xc3\xa9\" = 1\n"));
  EXPECT_FALSE(toml_guard("m = \"\"\"\n\xc3\xa9\n\"\xc3\xa9\" \\\"\xc3\xa9\n\"\"\"\nl = '''\n\xc3\xa9'\n'''\n"));
  EXPECT_FALSE(toml_guard("s = \"a\\\"\xc3\xa9\"\n"));  // an escaped quote does not end the string
  EXPECT_FALSE(toml_guard(""));
}

TEST(TomlGuard, StringsAndCommentsEndWhereTomlEndsThem) {
  expect_refused("s = \"a\" \xc3\xa9\n", 1, 9, "outside a string");
  expect_refused("s = 'a\\' \xc3\xa9\n", 1, 10, "outside a string");  // no escapes in literal strings
  expect_refused("# c\n\xc3\xa9", 2, 1, "outside a string");
  expect_refused("s = \"open\n\xc3\xa9", 2, 1, "outside a string");  // a basic string is one line
  expect_refused("m = \"\"\"x\"\"\"\xc3\xa9", 1, 12, "outside a string");
}

// A quote in the middle of a token opens no string in TOML: toml++ reads `0"kn...` as one bad
// value, so non-ASCII there is refused (fuzz_run_config_toml found toml++ reaching
// TOML_UNREACHABLE on it: tests/fuzz/regressions/fuzz_run_config_toml/quote_inside_a_value.toml).
TEST(TomlGuard, AQuoteInsideATokenOpensNoString) {
  expect_refused("protocol =0\"kn\xc5\x84\"\n", 1, 15, "U+0144 outside a string");
  expect_refused("a = x'\xc3\xa9'\n", 1, 7, "U+00E9");
  EXPECT_FALSE(toml_guard("a=\"\xc3\xa9\"\nb = [\"\xc3\xa9\",'\xc3\xa9']\nc = {d=\"\xc3\xa9\"}\n[e.\"\xc3\xa9\"]\n"));
}

TEST(TomlGuard, NulBytesAreRefusedEverywhere) {
  expect_refused(std::string("[wor\0ld]\n", 9), 1, 5, "NUL");
  expect_refused(std::string("# \0\n", 4), 1, 3, "NUL");
  expect_refused(std::string("s = \"\\\0\"", 8), 1, 7, "NUL");
}

TEST(TomlGuard, InvalidUtf8IsRefused) {
  expect_refused("# \xff\n", 1, 3, "invalid UTF-8");
  expect_refused("# \xc0\xaf\n", 1, 3, "invalid UTF-8");              // overlong '/'
  expect_refused("# \xe0\x80\xaf\n", 1, 3, "invalid UTF-8");          // overlong, 3 bytes
  expect_refused("# \xed\xa0\x80\n", 1, 3, "invalid UTF-8");          // a surrogate
  expect_refused("# \xf4\x90\x80\x80\n", 1, 3, "invalid UTF-8");      // above U+10FFFF
  expect_refused("s = \"\xc3\"", 1, 6, "invalid UTF-8");               // truncated
  expect_refused("# \xe2\x86", 1, 3, "invalid UTF-8");                 // truncated at the end
  expect_refused("# \xc3\xa9\xc3\xa9 \x80", 1, 6, "invalid UTF-8");  // columns count characters
}

}  // namespace
