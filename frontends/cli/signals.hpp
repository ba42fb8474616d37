// SIGINT/SIGTERM for the long-running commands (train, deploy, simproxy): while a SignalGuard
// lives, either signal stores its number in g_signal, which the command's loop polls (train:
// the library's stop callback polls it between vector steps and update rounds); the command
// then winds down (train stops within about a second and writes its checkpoint and policy if
// it stopped between episodes, deploy lands the drones) and exits 128 + signal. SA_RESETHAND:
// a second signal gets the default action and ends the program at once (files are written
// atomically, so that never leaves a torn one: a checkpoint being written stays a temp file,
// the previous checkpoint stays whole, and the next session removes the temp file).
#pragma once

#include <csignal>

namespace dener_cli {

// The signal received while a SignalGuard lived, or 0.
inline volatile std::sig_atomic_t g_signal = 0;

extern "C" inline void dener_cli_on_signal(int sig) { g_signal = sig; }

// Installs the handlers for the lifetime of the object (clearing g_signal), then restores the
// previous ones.
class SignalGuard {
 public:
  SignalGuard() {
    g_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = dener_cli_on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

inline const char* signal_name(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "signal"; }

}  // namespace dener_cli
