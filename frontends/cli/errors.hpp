// How the dener program fails, and so its exit status (main.cpp maps them):
//   2  UsageError: bad input from the user (options, config files, --set);
//   1  anything else at run time: the libraries' failures (dener::Error, thrown by dener.hpp and
//      render.hpp, with the library's message) and the program's own (RuntimeError: a file it
//      cannot write, a DDS call that failed, ...).
#pragma once

#include <dener/dener.hpp>

#include <stdexcept>
#include <string>
#include <utility>

namespace dener_cli {

// A failure of the program at run time that is not a library call's (exit status 1).
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad input from the user (exit status 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs body and returns what it returns; a dener::Error it throws is rethrown with `context`
// before the library's message, keeping its status: "cannot load the policy 'p.safetensors':
// dener_policy_load: ...". For the calls whose message alone would not say what the program
// was doing.
template <class F>
decltype(auto) with_context(const std::string& context, F&& body) {
  try {
    return std::forward<F>(body)();
  } catch (const dener::Error& e) {
    throw dener::Error(e.status(), context + ": " + e.what());
  }
}

}  // namespace dener_cli
