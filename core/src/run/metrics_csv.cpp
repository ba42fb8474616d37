#include "dener/core/run/metrics_csv.hpp"

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstring>
#include <filesystem>
#include <vector>

#include "../regular_file.hpp"
#include "dener/core/atomic_file.hpp"
#include "dener/core/error.hpp"

namespace dener::core::run {
namespace {

constexpr const char* kTermNames[] = {"bound", "collision", "capture", "distance", "network"};
static_assert(std::size(kTermNames) == kRewardTerms);

std::vector<std::string> columns() {
  std::vector<std::string> c = {"episode", "env_steps", "update_rounds", "pursuer_reward", "evader_reward"};
  for (const char* t : kTermNames) c.push_back(std::string("pursuer_") + t);
  for (const char* t : kTermNames) c.push_back(std::string("evader_") + t);
  for (const char* n : {"dist_min", "dist_mean", "dist_max", "captures", "mean_degree", "reach_share", "critic_loss",
                        "actor_loss", "noise_std", "elapsed_seconds"})
    c.push_back(n);
  return c;
}

[[noreturn]] void io_error(const std::string& what, const std::string& path) {
  fail(Errc::io, "cannot " + what + " '" + path + "': " + std::strerror(errno));
}

}  // namespace

MetricsCsv::~MetricsCsv() {
  if (f_) std::fclose(f_);
}

const std::string& MetricsCsv::header() {
  static const std::string h = [] {
    std::string s;
    for (const std::string& c : columns()) s += (s.empty() ? "" : ",") + c;
    return s;
  }();
  return h;
}

// One row per episode, ~300 bytes: millions of episodes fit; more is not a metrics file.
constexpr uint64_t kMaxMetricsBytes = uint64_t{4} << 30;

MetricsCsv::Kept MetricsCsv::read_kept(const std::string& path, int64_t episodes) {
  Kept k;
  k.text = header() + "\n";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return k;  // a new file is started
  // A FIFO or a device in its place is refused (Errc::io), not opened: a FIFO would block.
  const std::string text = read_regular_file(path, kMaxMetricsBytes);
  k.existed = true;
  size_t pos = text.find('\n');
  if (pos == std::string::npos || text.substr(0, pos) != header())
    fail(Errc::format, path + " does not start with the header this dener writes; move it away to resume");
  const size_t n_cols = columns().size();
  ++pos;
  while (pos < text.size() && k.rows < episodes) {
    const size_t end = text.find('\n', pos);
    if (end == std::string::npos) break;  // a torn last row (a crash while writing)
    const std::string row = text.substr(pos, end - pos);
    if (static_cast<size_t>(std::count(row.begin(), row.end(), ',')) + 1 != n_cols) break;
    if (std::strtoll(row.c_str(), nullptr, 10) != k.rows) break;  // rows must be 0, 1, 2, ...
    k.text += row + "\n";
    k.elapsed = std::strtod(row.c_str() + row.rfind(',') + 1, nullptr);
    ++k.rows;
    pos = end + 1;
  }
  return k;
}

void MetricsCsv::start(const std::string& path, const std::string& text) {
  write_file_atomic(path, text);
  if (f_) std::fclose(f_);
  f_ = std::fopen(path.c_str(), "a");
  if (!f_) io_error("open for appending", path);
  path_ = path;
  pending_ = 0;
  last_flush_ = std::chrono::steady_clock::now();
}

void MetricsCsv::append(const learn::EpisodeMetrics& m) {
  if (!f_) fail(Errc::state, "metrics.csv is not open");
  char buf[1024];
  int n = std::snprintf(buf, sizeof buf, "%" PRId64 ",%" PRId64 ",%" PRId64 ",%.9g,%.9g", m.episode, m.env_steps,
                        m.update_rounds, m.pursuer_reward, m.evader_reward);
  auto add = [&](double v) {
    if (n > 0 && static_cast<size_t>(n) < sizeof buf)
      n += std::snprintf(buf + n, sizeof buf - static_cast<size_t>(n), ",%.9g", v);
  };
  for (double v : m.pursuer_terms) add(v);
  for (double v : m.evader_terms) add(v);
  for (double v : {m.dist_min, m.dist_mean, m.dist_max, m.captures, m.mean_degree, m.reach_share, m.critic_loss,
                   m.actor_loss, m.noise_std, m.elapsed_seconds})
    add(v);
  if (n < 0 || static_cast<size_t>(n) >= sizeof buf - 1) fail(Errc::internal, "metrics.csv: row too long");
  buf[n++] = '\n';
  if (std::fwrite(buf, 1, static_cast<size_t>(n), f_) != static_cast<size_t>(n)) io_error("write", path_);
  // Flush every few rows and at least once a second: a crash loses at most a few rows.
  const auto now = std::chrono::steady_clock::now();
  if (++pending_ >= 16 || now - last_flush_ > std::chrono::seconds(1)) flush();
}

void MetricsCsv::flush() {
  if (!f_) return;
  if (std::fflush(f_) != 0) io_error("write", path_);
  pending_ = 0;
  last_flush_ = std::chrono::steady_clock::now();
}

}  // namespace dener::core::run
