// The progress of `dener train` on stderr: a redrawn bar on a terminal, plain lines every ~2 s
// otherwise (a pipe, a log file).
#pragma once

#include <dener/dener.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <string>

namespace dener_cli {

// "3.2s", "41s", "2m05s", "1h02m"; "?" for a negative or non-finite time.
std::string duration_text(double seconds);

// printf of one value ("%.3f").
std::string fmt(const char* format, double v);

class ProgressView {
 public:
  // start: the episode this session starts from; elapsed_base: the run's elapsed seconds then.
  ProgressView(bool tty, int64_t start, int64_t total, double elapsed_base);

  // One finished episode; elapsed: the run's training time (metrics.csv's elapsed_seconds).
  void episode(const dener_episode_metrics& m, double elapsed);
  // A message on its own line (the bar is redrawn below it on the next episode).
  void message(const std::string& text);
  // Plain lines only (checkpoint notes would clutter a terminal).
  void note(const std::string& text);
  // The final state, then a newline.
  void finish();

 private:
  struct Sample {
    double reward, dist, t;
  };
  static constexpr size_t kWindow = 100;
  using Clock = std::chrono::steady_clock;

  void draw();
  double rate() const;
  double session_rate() const;

  bool tty_;
  int64_t start_, total_;
  double elapsed_base_;
  int64_t episodes_ = 0;
  double elapsed_ = 0.0;
  std::deque<Sample> window_;
  Clock::time_point last_draw_ = Clock::now();
  bool drawn_ = false;
};

}  // namespace dener_cli
