#include "progress_view.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>

namespace dener_cli {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string duration_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds < 10.0) return fmt("%.1fs", seconds);
  const auto s = static_cast<int64_t>(seconds + 0.5);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%" PRId64 "h%02" PRId64 "m", s / 3600, (s / 60) % 60);
  else if (s >= 60)
    std::snprintf(buf, sizeof buf, "%" PRId64 "m%02" PRId64 "s", s / 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%" PRId64 "s", s);
  return buf;
}

ProgressView::ProgressView(bool tty, int64_t start, int64_t total, double elapsed_base)
    : tty_(tty), start_(start), total_(total), elapsed_base_(elapsed_base) {}

void ProgressView::episode(const dener_episode_metrics& m, double elapsed) {
  window_.push_back({m.pursuer_reward, m.dist_mean, elapsed});
  if (window_.size() > kWindow) window_.pop_front();
  episodes_ = m.episode + 1;
  elapsed_ = elapsed;
  const auto now = Clock::now();
  if (now - last_draw_ < (tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(2000))) return;
  last_draw_ = now;
  draw();
}

void ProgressView::message(const std::string& text) {
  if (tty_ && drawn_) std::fputs("\r\x1b[K", stderr);
  std::fprintf(stderr, "%s\n", text.c_str());
  drawn_ = false;
}

void ProgressView::note(const std::string& text) {
  if (!tty_) message(text);
}

void ProgressView::finish() {
  if (episodes_ <= start_) return;
  draw();
  if (tty_) std::fputc('\n', stderr);
  drawn_ = false;
}

// Episodes per second over the window (the recent rate), else over this session.
double ProgressView::rate() const {
  if (window_.size() >= 2 && window_.back().t - window_.front().t > 0.05)
    return static_cast<double>(window_.size() - 1) / (window_.back().t - window_.front().t);
  return session_rate();
}

// Episodes per second over this session, checkpoints included.
double ProgressView::session_rate() const {
  if (elapsed_ - elapsed_base_ > 0.0) return static_cast<double>(episodes_ - start_) / (elapsed_ - elapsed_base_);
  return 0.0;
}

void ProgressView::draw() {
  double reward = 0.0, dist = 0.0;
  for (const Sample& s : window_) {
    reward += s.reward;
    dist += s.dist;
  }
  const double n = static_cast<double>(std::max<size_t>(window_.size(), 1));
  const double r = rate();
  // The ETA from the session's mean rate: the recent one drops to a sixth around each
  // checkpoint, and an ETA from it jumped from 2m to 15m after every one of them.
  const double mean = session_rate();
  const double eta = mean > 0.0 ? static_cast<double>(std::max<int64_t>(total_ - episodes_, 0)) / mean : NAN;
  const std::string tail = "  " + fmt("%.0f", r) + " ep/s  ETA " + duration_text(eta) + "  R_p " +
                           fmt("%.3g", reward / n) + "  dist " + fmt("%.3f", dist / n);
  if (tty_) {
    constexpr int kBar = 20;
    const double frac =
        total_ > 0 ? std::clamp(static_cast<double>(episodes_) / static_cast<double>(total_), 0.0, 1.0) : 1.0;
    const int full = static_cast<int>(frac * kBar + 1e-9);
    std::string bar(static_cast<size_t>(full), '#');
    bar.append(static_cast<size_t>(kBar - full), '.');
    std::fprintf(stderr, "\r[%s] %" PRId64 "/%" PRId64 " ep%s\x1b[K", bar.c_str(), episodes_, total_, tail.c_str());
    drawn_ = true;
  } else {
    std::fprintf(stderr, "train: episode %" PRId64 "/%" PRId64 " (%.1f%%)%s  elapsed %s\n", episodes_, total_,
                 total_ > 0 ? 100.0 * static_cast<double>(episodes_) / static_cast<double>(total_) : 100.0,
                 tail.c_str(), duration_text(elapsed_).c_str());
  }
  std::fflush(stderr);
}

}  // namespace dener_cli
