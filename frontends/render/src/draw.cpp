// Drawing: snapshots and trajectory images into RGB cv::Mats, anti-aliased, deterministic.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "internal.hpp"

namespace dener::render {
namespace {

// Sub-pixel precision of OpenCV's drawing calls: coordinates are fixed point with 4 bits.
constexpr int kShift = 4;
constexpr double kOne = 16.0;
// Beyond this many pixels a shape cannot be represented in OpenCV's fixed point; it is then
// far larger than any image and is skipped (a circle) or clipped (a line).
constexpr double kMaxPixels = 4.0e6;

cv::Scalar colour(const uint8_t c[3]) { return cv::Scalar(c[0], c[1], c[2]); }

// a + (b - a) t, per channel, rounded.
cv::Scalar mix(const cv::Scalar& a, const cv::Scalar& b, double t) {
  cv::Scalar out;
  for (int k = 0; k < 3; ++k) out[k] = std::round(a[k] + (b[k] - a[k]) * t);
  return out;
}

struct Font {
  int face = cv::FONT_HERSHEY_DUPLEX;
  double scale = 0.6;
  int thickness = 1;
};

std::string format_metres(double m) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g m", m);
  return buf;
}

std::string format_seconds(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f", t);
  return buf;
}

// Everything that draws, in the pixel frame of one layout.
class Painter {
 public:
  Painter(cv::Mat& img, const Layout& layout) : img_(img), L_(layout) {}

  double col(double x) const { return L_.center_col + L_.scale * (x - L_.cx); }
  double row(double y) const { return L_.center_row - L_.scale * (y - L_.cy); }
  double px(double metres) const { return metres * L_.scale; }

  // A disc of radius r pixels around pixel (u, v), filled (thickness < 0) or an outline.
  void circle(cv::Mat& target, double u, double v, double r, const cv::Scalar& c, int thickness) const {
    if (!(r > 0) || r > kMaxPixels) return;
    const double pad = (thickness > 0 ? thickness : 0) + 2.0;
    const double w = target.cols - 1, h = target.rows - 1;
    const double du = u < 0 ? -u : (u > w ? u - w : 0.0);
    const double dv = v < 0 ? -v : (v > h ? v - h : 0.0);
    if (std::hypot(du, dv) > r + pad) return;  // entirely off the image
    if (thickness > 0) {
      const double fu = std::max(std::fabs(u), std::fabs(u - w)), fv = std::max(std::fabs(v), std::fabs(v - h));
      if (std::hypot(fu, fv) < r - pad) return;  // the outline lies wholly outside the image
    }
    cv::circle(target, fixed(u, v), static_cast<int>(std::lround(r * kOne)), c, thickness, cv::LINE_AA, kShift);
  }

  void disc(double u, double v, double r, const cv::Scalar& c) const { circle(img_, u, v, r, c, cv::FILLED); }
  void ring(double u, double v, double r, const cv::Scalar& c, int thickness) const {
    circle(img_, u, v, r, c, thickness);
  }

  // A body: a disc of its true radius (at least 1 pixel) with a thin darker rim.
  void body(double u, double v, double r, const cv::Scalar& fill) const {
    r = std::max(r, 1.0);
    disc(u, v, r, fill);
    if (r >= 3.0) ring(u, v, r, mix(fill, cv::Scalar(0, 0, 0), 0.35), 1);
  }

  // A segment between pixels, clipped to the image (plus a border) in double precision first.
  void line(double u0, double v0, double u1, double v1, const cv::Scalar& c, int thickness) const {
    const double lo_u = -16.0 - thickness, hi_u = img_.cols + 16.0 + thickness;
    const double lo_v = -16.0 - thickness, hi_v = img_.rows + 16.0 + thickness;
    double t0 = 0.0, t1 = 1.0;
    const double du = u1 - u0, dv = v1 - v0;
    const double p[4] = {-du, du, -dv, dv};
    const double q[4] = {u0 - lo_u, hi_u - u0, v0 - lo_v, hi_v - v0};
    for (int k = 0; k < 4; ++k) {
      if (p[k] == 0.0) {
        if (q[k] < 0) return;  // parallel to this edge and outside it
        continue;
      }
      const double t = q[k] / p[k];
      if (p[k] < 0) {
        if (t > t1) return;
        t0 = std::max(t0, t);
      } else {
        if (t < t0) return;
        t1 = std::min(t1, t);
      }
    }
    cv::line(img_, fixed(u0 + t0 * du, v0 + t0 * dv), fixed(u0 + t1 * du, v0 + t1 * dv), c, thickness, cv::LINE_AA,
             kShift);
  }

  cv::Size text_size(const std::string& s, const Font& f, int* baseline = nullptr) const {
    int b = 0;
    const cv::Size size = cv::getTextSize(s, f.face, f.scale, f.thickness, &b);
    if (baseline) *baseline = b;
    return size;
  }
  // Text with its left end at column u and its capital letters centred on row v.
  void text(const std::string& s, int u, int v, const Font& f, const cv::Scalar& c) const {
    const cv::Size size = text_size(s, f);
    cv::putText(img_, s, cv::Point(u, v + size.height / 2), f.face, f.scale, c, f.thickness, cv::LINE_AA);
  }

 private:
  static cv::Point fixed(double u, double v) {
    return cv::Point(static_cast<int>(std::lround(u * kOne)), static_cast<int>(std::lround(v * kOne)));
  }

  cv::Mat& img_;
  const Layout& L_;
};

// Blends `c` with weight alpha * mask / 255 into img: a translucent fill of the mask's area.
void blend_mask(cv::Mat& img, const cv::Mat& mask, const cv::Scalar& c, double alpha) {
  const int a = static_cast<int>(std::lround(alpha * 255.0));
  for (int v = 0; v < img.rows; ++v) {
    cv::Vec3b* p = img.ptr<cv::Vec3b>(v);
    const uint8_t* m = mask.ptr<uint8_t>(v);
    for (int u = 0; u < img.cols; ++u) {
      if (!m[u]) continue;
      const int w = (m[u] * a + 127) / 255;  // 0 .. a
      for (int k = 0; k < 3; ++k)
        p[u][k] = static_cast<uint8_t>((p[u][k] * (255 - w) + static_cast<int>(c[k]) * w + 127) / 255);
    }
  }
}

struct LegendItem {
  enum Kind { Disc, Ring, Line } kind;
  cv::Scalar c;
  std::string label;
};

struct Style {
  cv::Scalar pursuer, evader, obstacle, edge, bg, text, arena;
  Font title, label;
  double swatch = 7;  // legend swatch radius, pixels
};

Style make_style(const Options& o, const Layout& L) {
  Style s;
  s.pursuer = colour(o.c.pursuer_rgb);
  s.evader = colour(o.c.evader_rgb);
  s.obstacle = colour(o.c.obstacle_rgb);
  s.edge = colour(o.c.edge_rgb);
  s.bg = colour(o.c.background_rgb);
  s.text = colour(o.c.text_rgb);
  s.arena = mix(s.bg, s.text, 0.22);
  s.title.scale = std::max(0.8 * L.ui, 0.42);
  s.title.thickness = std::max(1, static_cast<int>(std::lround(1.3 * L.ui)));
  s.label.scale = std::max(0.62 * L.ui, 0.36);  // Hershey text below ~0.36 is illegible
  s.label.thickness = std::max(1, static_cast<int>(std::lround(1.0 * L.ui)));
  s.swatch = std::max(4.0, 7.0 * L.ui);
  return s;
}

void draw_arena(const Painter& p, const Style& st, const SceneConfig& cfg) {
  const double a = cfg.arena_half_size;
  const double xs[5] = {-a, a, a, -a, -a}, ys[5] = {-a, -a, a, a, -a};
  for (int k = 0; k < 4; ++k)
    p.line(p.col(xs[k]), p.row(ys[k]), p.col(xs[k + 1]), p.row(ys[k + 1]), st.arena, 1);
}

void draw_obstacles(const Painter& p, const Style& st, const SceneConfig& cfg, const std::vector<double>& obs) {
  for (int32_t k = 0; k < cfg.n_obstacles; ++k)
    p.body(p.col(obs[2 * k]), p.row(obs[2 * k + 1]), p.px(cfg.obstacle_radius), st.obstacle);
}

void draw_agents(const Painter& p, const Style& st, const SceneConfig& cfg, const std::vector<double>& pos) {
  for (int32_t i = 0; i < cfg.n_agents(); ++i) {
    const bool pursuer = i < cfg.n_pursuers;
    p.body(p.col(pos[2 * i]), p.row(pos[2 * i + 1]), p.px(pursuer ? cfg.pursuer_radius : cfg.evader_radius),
           pursuer ? st.pursuer : st.evader);
  }
}

void draw_evader_highlight(const Painter& p, const Style& st, const Layout& L, const SceneConfig& cfg,
                           const std::vector<double>& pos) {
  const double r = std::max(p.px(cfg.evader_radius), 1.0);
  const double ring = std::max(2.2 * r, r + 9.0 * L.ui);
  const int t = std::max(1, static_cast<int>(std::lround(1.6 * L.ui)));
  for (int32_t i = cfg.n_pursuers; i < cfg.n_agents(); ++i)
    p.ring(p.col(pos[2 * i]), p.row(pos[2 * i + 1]), ring, st.evader, t);
}

void clear_margins(cv::Mat& img, const Layout& L, const Style& st) {
  const int W = L.width, H = L.height, m = L.margin;
  if (m > 0) {
    img(cv::Rect(0, 0, W, m)).setTo(st.bg);
    img(cv::Rect(0, H - m, W, m)).setTo(st.bg);
    img(cv::Rect(0, 0, m, H)).setTo(st.bg);
    img(cv::Rect(W - m, 0, m, H)).setTo(st.bg);
  }
}

// Top band: title on the left, time on the right; the title shrinks to leave room.
void draw_top_band(const Painter& p, const Options& o, const Layout& L, const Style& st, const std::string& time_text) {
  const int left = L.margin, right = L.width - 1 - L.margin;
  const int top_row = L.margin / 2;
  int time_w = 0;
  if (o.c.show_time && !time_text.empty()) {
    const cv::Size ts = p.text_size(time_text, st.label);
    time_w = ts.width;
    p.text(time_text, right - ts.width, top_row, st.label, st.text);
  }
  if (!o.title.empty()) {
    Font f = st.title;
    const int room = right - left - (time_w > 0 ? time_w + std::max(10, static_cast<int>(20 * L.ui)) : 0);
    const int w = p.text_size(o.title, f).width;
    if (w > room && room > 0) f.scale *= std::max(0.4, static_cast<double>(room) / w);
    p.text(o.title, left, top_row, f, st.text);
  }
}

// Bottom band, left: the scale bar (a bar with end ticks) and its label. Returns the column
// right of the label.
int draw_scale_bar(cv::Mat& img, const Painter& p, const Layout& L, const Style& st) {
  const int n = L.bar_pixels, t = std::max(2, static_cast<int>(std::lround(3.0 * L.ui)));
  const int y0 = L.bar_row - t / 2;
  cv::rectangle(img, cv::Point(L.bar_col, y0), cv::Point(L.bar_col + n - 1, y0 + t - 1), st.text, cv::FILLED,
                cv::LINE_8);
  const int tick_w = std::max(1, t / 2), tick_h = std::max(3, static_cast<int>(std::lround(5.0 * L.ui)));
  cv::rectangle(img, cv::Point(L.bar_col, L.bar_row - tick_h), cv::Point(L.bar_col + tick_w - 1, L.bar_row + tick_h),
                st.text, cv::FILLED, cv::LINE_8);
  cv::rectangle(img, cv::Point(L.bar_col + n - tick_w, L.bar_row - tick_h),
                cv::Point(L.bar_col + n - 1, L.bar_row + tick_h), st.text, cv::FILLED, cv::LINE_8);
  const std::string label = format_metres(L.bar_metres);
  const int gap = static_cast<int>(std::lround(8 * L.ui)) + 1;
  p.text(label, L.bar_col + n + gap, L.bar_row, st.label, st.text);
  return L.bar_col + n + gap + p.text_size(label, st.label).width;
}

// Pixels between a legend swatch and its label (in), and between items (out).
struct LegendGaps {
  int in, out;
};
LegendGaps legend_gaps(double swatch) {
  return {static_cast<int>(std::lround(swatch * 0.8)) + 1, static_cast<int>(std::lround(swatch * 2.0)) + 1};
}

// The width of legend items [from, to) drawn on one row.
int legend_row_width(const Painter& p, const std::vector<LegendItem>& legend, size_t from, size_t to, const Font& font,
                     double swatch) {
  const LegendGaps gaps = legend_gaps(swatch);
  int w = 0;
  for (size_t k = from; k < to; ++k) {
    w += static_cast<int>(std::lround(2 * swatch)) + gaps.in + p.text_size(legend[k].label, font).width;
    if (k + 1 < to) w += gaps.out;
  }
  return w;
}

// How the legend is set: its font and swatch radius, the rows (items [0, split) on the first,
// the rest on the second), their pitch and the widest row's width.
struct LegendFit {
  Font font;
  double swatch;
  size_t split;
  int pitch, width;
};

// One row if it fits in `room`, else two rows if the band is tall enough, shrunk only as a
// last resort.
LegendFit fit_legend(const Painter& p, const Layout& L, const Style& st, const std::vector<LegendItem>& legend,
                     int room) {
  LegendFit fit{st.label, st.swatch, legend.size(), 0, 0};
  Font& f = fit.font;
  double& sw = fit.swatch;
  const size_t n = legend.size();
  const int text_h = p.text_size("Ag", f).height;
  fit.pitch = std::max(static_cast<int>(std::lround(2 * sw)), text_h) + static_cast<int>(std::lround(6 * L.ui));
  int w = legend_row_width(p, legend, 0, n, f, sw);
  if (w > room && n > 1 && 2 * fit.pitch <= L.margin) {
    fit.split = (n + 1) / 2;
    w = std::max(legend_row_width(p, legend, 0, fit.split, f, sw), legend_row_width(p, legend, fit.split, n, f, sw));
  }
  if (w > room && room > 0) {
    const double k = std::max(0.35, static_cast<double>(room) / w);
    f.scale *= k;
    sw *= k;
    w = fit.split == n ? legend_row_width(p, legend, 0, n, f, sw)
                       : std::max(legend_row_width(p, legend, 0, fit.split, f, sw),
                                  legend_row_width(p, legend, fit.split, n, f, sw));
  }
  fit.width = w;
  return fit;
}

// The legend's swatches and labels, right-aligned in the bottom band as `fit` sets them.
void draw_legend(const Painter& p, const Options& o, const Layout& L, const Style& st,
                 const std::vector<LegendItem>& legend, const LegendFit& fit) {
  const Font& f = fit.font;
  const double sw = fit.swatch;
  const LegendGaps gaps = legend_gaps(sw);
  const int u_start = L.width - 1 - L.margin - fit.width;
  int u = u_start;
  int v = fit.split == legend.size() ? L.bar_row : L.bar_row - fit.pitch / 2;
  for (size_t k = 0; k < legend.size(); ++k) {
    if (k == fit.split) {
      u = u_start;
      v += fit.pitch;
    }
    const LegendItem& item = legend[k];
    const double cu = u + sw, cv_ = v;
    switch (item.kind) {
      case LegendItem::Disc: p.body(cu, cv_, sw, item.c); break;
      case LegendItem::Ring:
        p.ring(cu, cv_, sw - 1, item.c, std::max(1, static_cast<int>(std::lround(1.6 * L.ui))));
        break;
      case LegendItem::Line: p.line(cu - sw, cv_, cu + sw, cv_, item.c, std::max(1, o.c.line_thickness)); break;
    }
    u += static_cast<int>(std::lround(2 * sw)) + gaps.in;
    p.text(item.label, u, v, f, st.text);
    u += p.text_size(item.label, f).width + gaps.out;
  }
}

// The margins: cleared to the background, then title and time on top, scale bar and legend
// at the bottom.
void draw_bands(cv::Mat& img, const Painter& p, const Options& o, const Layout& L, const Style& st,
                const std::string& time_text, const std::vector<LegendItem>& legend) {
  clear_margins(img, L, st);
  draw_top_band(p, o, L, st, time_text);
  int used = L.margin;  // the bottom band's columns taken from the left
  if (o.c.show_scale_bar && L.bar_pixels > 0) used = draw_scale_bar(img, p, L, st);
  if (o.c.show_legend && !legend.empty()) {
    const int right = L.width - 1 - L.margin;
    const int room = right - used - std::max(8, static_cast<int>(std::lround(18 * L.ui)));
    draw_legend(p, o, L, st, legend, fit_legend(p, L, st, legend, room));
  }
}

std::vector<LegendItem> body_legend(const Style& st, const SceneConfig& cfg) {
  std::vector<LegendItem> items;
  items.push_back({LegendItem::Disc, st.pursuer, "pursuer"});
  items.push_back({LegendItem::Disc, st.evader, "evader"});
  if (cfg.n_obstacles > 0) items.push_back({LegendItem::Disc, st.obstacle, "obstacle"});
  return items;
}

// Unordered pairs {i, j} with j in N_i or i in N_j, each once, sorted.
std::vector<std::pair<int32_t, int32_t>> edge_pairs(const Frame& f) {
  std::vector<std::pair<int32_t, int32_t>> pairs;
  if (f.offsets.empty()) return pairs;
  pairs.reserve(f.indices.size());
  for (size_t i = 0; i + 1 < f.offsets.size(); ++i)
    for (int32_t k = f.offsets[i]; k < f.offsets[i + 1]; ++k) {
      const int32_t j = f.indices[static_cast<size_t>(k)];
      const int32_t a = static_cast<int32_t>(i);
      if (j == a) continue;
      pairs.emplace_back(std::min(a, j), std::max(a, j));
    }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

double nice_length(double x) {
  if (!(x > 0)) return 0;
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double c : {10.0, 5.0, 2.0, 1.0})
    if (c * p <= x * (1 + 1e-9)) return c * p;
  return p;
}

}  // namespace

Layout make_layout(const Options& opts, const SceneConfig& cfg) {
  Layout L;
  const dener_render_options& o = opts.c;
  L.width = o.width;
  L.height = o.height;
  L.margin = o.margin;
  L.view_half = o.view_half_size > 0 ? o.view_half_size : 1.1 * cfg.arena_half_size;
  L.cx = o.view_center[0];
  L.cy = o.view_center[1];
  const int min_side = std::min(o.width, o.height);
  L.scale = (min_side - 2.0 * o.margin) / (2.0 * L.view_half);
  L.center_col = (o.width - 1) / 2.0;
  L.center_row = (o.height - 1) / 2.0;
  L.bar_metres = nice_length(0.5 * L.view_half);
  L.bar_pixels = static_cast<int>(std::lround(L.scale * L.bar_metres));
  L.bar_col = o.margin;
  L.bar_row = o.height - 1 - o.margin / 2;
  L.ui = min_side / 800.0 * o.font_scale;
  return L;
}

cv::Mat draw_snapshot(const Options& opts, const SceneConfig& cfg, const Frame& frame) {
  const Layout L = make_layout(opts, cfg);
  const Style st = make_style(opts, L);
  cv::Mat img(L.height, L.width, CV_8UC3, st.bg);
  Painter p(img, L);
  std::vector<LegendItem> legend = body_legend(st, cfg);

  const bool cr = opts.c.show_cr_circles && cfg.protocol == DENER_PROTOCOL_CR && cfg.n_pursuers > 0;
  if (cr) {
    // The union of the coverage discs, lightly tinted, then every circle as a thin outline.
    cv::Mat mask(L.height, L.width, CV_8UC1, cv::Scalar(0));
    const double r = p.px(cfg.d_cr);
    for (int32_t i = 0; i < cfg.n_pursuers; ++i)
      p.circle(mask, p.col(frame.agents[2 * i]), p.row(frame.agents[2 * i + 1]), r, cv::Scalar(255), cv::FILLED);
    blend_mask(img, mask, st.pursuer, 0.07);
    const cv::Scalar rim = mix(st.bg, st.pursuer, 0.45);
    for (int32_t i = 0; i < cfg.n_pursuers; ++i)
      p.ring(p.col(frame.agents[2 * i]), p.row(frame.agents[2 * i + 1]), r, rim, 1);
  }
  if (opts.c.show_arena) draw_arena(p, st, cfg);
  if (opts.c.show_edges) {
    const auto pairs = edge_pairs(frame);
    for (const auto& [i, j] : pairs)
      p.line(p.col(frame.agents[2 * i]), p.row(frame.agents[2 * i + 1]), p.col(frame.agents[2 * j]),
             p.row(frame.agents[2 * j + 1]), st.edge, opts.c.line_thickness);
    if (!pairs.empty()) legend.push_back({LegendItem::Line, st.edge, "link"});
  }
  draw_obstacles(p, st, cfg, frame.obstacles);
  draw_agents(p, st, cfg, frame.agents);
  if (opts.c.highlight_evader) draw_evader_highlight(p, st, L, cfg, frame.agents);
  if (cr) legend.push_back({LegendItem::Ring, mix(st.bg, st.pursuer, 0.6), "CR range"});

  const std::string time_text = "t = " + format_seconds(static_cast<double>(frame.steps) * cfg.dt) + " s";
  draw_bands(img, p, opts, L, st, time_text, legend);
  return img;
}

cv::Mat draw_trajectory(const Options& opts, const SceneConfig& cfg, const std::vector<Frame>& frames) {
  const Layout L = make_layout(opts, cfg);
  const Style st = make_style(opts, L);
  cv::Mat img(L.height, L.width, CV_8UC3, st.bg);
  Painter p(img, L);
  const Frame& first = frames.front();
  const Frame& last = frames.back();

  if (opts.c.show_arena) draw_arena(p, st, cfg);
  draw_obstacles(p, st, cfg, last.obstacles);

  // Tails: segment k joins frames k and k+1 (never across an episode change). Its age f runs
  // from 1/(K-1) (oldest) to 1 (newest): colour from light to full, thickness from thin to
  // 2 * line_thickness. Drawn oldest first, so newer tails lie on top.
  const size_t K = frames.size();
  const int t_max = 2 * opts.c.line_thickness;
  const int t_min = std::max(1, t_max / 3);
  for (size_t k = 0; k + 1 < K; ++k) {
    const Frame& a = frames[k];
    const Frame& b = frames[k + 1];
    if (a.episode != b.episode) continue;
    const double f = static_cast<double>(k + 1) / static_cast<double>(K - 1);
    const int t = t_min + static_cast<int>(std::lround((t_max - t_min) * f));
    for (int32_t i = 0; i < cfg.n_agents(); ++i) {
      const cv::Scalar c = mix(st.bg, i < cfg.n_pursuers ? st.pursuer : st.evader, 0.18 + 0.82 * f);
      p.line(p.col(a.agents[2 * i]), p.row(a.agents[2 * i + 1]), p.col(b.agents[2 * i]), p.row(b.agents[2 * i + 1]),
             c, t);
    }
  }
  // Start markers: hollow rings of the body's radius where each agent's recorded path begins.
  const int ring_t = std::max(1, static_cast<int>(std::lround(1.6 * L.ui)));
  for (int32_t i = 0; i < cfg.n_agents(); ++i) {
    const bool pursuer = i < cfg.n_pursuers;
    const double r = std::max(p.px(pursuer ? cfg.pursuer_radius : cfg.evader_radius), 2.0);
    p.ring(p.col(first.agents[2 * i]), p.row(first.agents[2 * i + 1]), r, pursuer ? st.pursuer : st.evader, ring_t);
  }
  // End markers: the bodies, filled, at the last frame.
  draw_agents(p, st, cfg, last.agents);
  if (opts.c.highlight_evader) draw_evader_highlight(p, st, L, cfg, last.agents);

  std::vector<LegendItem> legend = body_legend(st, cfg);
  legend.push_back({LegendItem::Ring, st.text, "start"});
  const std::string time_text =
      "t = " + format_seconds(static_cast<double>(first.steps) * cfg.dt) + " - " +
      format_seconds(static_cast<double>(last.steps) * cfg.dt) + " s";
  draw_bands(img, p, opts, L, st, time_text, legend);
  return img;
}

}  // namespace dener::render
