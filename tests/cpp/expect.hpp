// Assertion helpers shared by the C++ binding's tests.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "dener/dener.hpp"

namespace dener_test {

// Does text contain part? For checking that an error message names what it should.
inline ::testing::AssertionResult Contains(const char* text, const std::string& part) {
  if (std::string(text).find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << '"' << text << "\" does not contain \"" << part << '"';
}

// Runs f, expects a dener::Error, and returns it for further checks.
template <class F>
dener::Error expect_error(F&& f) {
  try {
    f();
  } catch (const dener::Error& e) {
    return e;
  }
  ADD_FAILURE() << "no dener::Error thrown";
  return dener::Error(DENER_OK, "");
}

}  // namespace dener_test
