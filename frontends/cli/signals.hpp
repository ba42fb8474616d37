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

// Installs handler for sig with flags, keeping the previous action in *old.
inline void install_handler(int sig, void (*handler)(int), int flags, struct sigaction* old) {
  struct sigaction sa {};
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = flags;
  sigaction(sig, &sa, old);
}

// The signal received while a SignalGuard lived, or 0.
inline volatile std::sig_atomic_t g_signal = 0;

extern "C" inline void dener_cli_on_signal(int sig) { g_signal = sig; }

// Installs the handlers for the lifetime of the object (clearing g_signal), then restores the
// previous ones.
class SignalGuard {
 public:
  SignalGuard() {
    g_signal = 0;
    install_handler(SIGINT, dener_cli_on_signal, SA_RESETHAND, &old_int_);
    install_handler(SIGTERM, dener_cli_on_signal, SA_RESETHAND, &old_term_);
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

// SIGUSR1 for dener deploy: while a RearmSignal lives, the operator's `kill -USR1` sets
// g_rearm, which deploy polls once per tick (takeoff for the landed pursuers with fresh poses).
inline volatile std::sig_atomic_t g_rearm = 0;

extern "C" inline void dener_cli_on_rearm(int) { g_rearm = 1; }

class RearmSignal {
 public:
  RearmSignal() {
    g_rearm = 0;
    install_handler(SIGUSR1, dener_cli_on_rearm, SA_RESTART, &old_);
  }
  ~RearmSignal() { sigaction(SIGUSR1, &old_, nullptr); }
  RearmSignal(const RearmSignal&) = delete;
  RearmSignal& operator=(const RearmSignal&) = delete;

 private:
  struct sigaction old_ {};
};

inline const char* signal_name(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "signal"; }

}  // namespace dener_cli
