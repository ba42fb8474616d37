// metrics.csv of a run directory: a header, then one row per finished episode (episode 0, 1,
// 2, ...), the fields of learn::EpisodeMetrics with elapsed_seconds last.
//
// Rows are appended as episodes finish and flushed every few rows and at least once a second,
// so a crash loses at most a few rows, and a crash in the middle of a row leaves a torn last
// line. Resuming keeps the rows of the episodes the checkpoint holds, in order, up to the first
// torn, malformed or out-of-order one, and rewrites the file with them (atomically) before
// appending again.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include "dener/core/learn/trainer.hpp"

namespace dener::core::run {

class MetricsCsv {
 public:
  MetricsCsv() = default;
  MetricsCsv(const MetricsCsv&) = delete;
  MetricsCsv& operator=(const MetricsCsv&) = delete;
  ~MetricsCsv();

  // The header line (no newline): episode, env_steps, ..., elapsed_seconds.
  static const std::string& header();

  // What a resume keeps of an existing file.
  struct Kept {
    std::string text;      // the header and the rows kept, each line ending in '\n'
    int64_t rows = 0;      // rows kept: episodes 0 .. rows-1
    double elapsed = 0.0;  // elapsed_seconds of the last row kept (0 without rows)
    bool existed = false;  // false: there was no file (text is the header alone)
  };
  // The rows of `path` for episodes 0 .. episodes-1 (see the top of this file). Throws
  // Errc::format if the file does not start with header(), Errc::io if it cannot be read.
  static Kept read_kept(const std::string& path, int64_t episodes);

  // Replaces `path` with `text` (atomically) and opens it for appending rows.
  void start(const std::string& path, const std::string& text);
  // One row; elapsed_seconds is m's. Throws Errc::io when the row cannot be written.
  void append(const learn::EpisodeMetrics& m);
  // Hands the rows written so far to the operating system. Throws Errc::io on failure.
  void flush();

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  int pending_ = 0;
  std::chrono::steady_clock::time_point last_flush_ = std::chrono::steady_clock::now();
};

}  // namespace dener::core::run
