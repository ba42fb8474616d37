// libdener_render through its C ABI (render.h) only: pixel-level checks of snapshots,
// trajectory images and videos, determinism, and every error path. The world comes from
// libdener's C ABI (dener.h). OpenCV is used here only to read the PNG and video files back.
// The tests run with DISPLAY unset: the renderer must be fully offscreen.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "dener/dener.h"
#include "dener/render.h"

namespace fs = std::filesystem;

namespace {

using Rgb = std::array<int, 3>;

// ----- fixtures and helpers ------------------------------------------------------------------

struct World {
  dener_world* w = nullptr;
  dener_world_config cfg{};
  World(int np, int ne, int no, double L, int protocol, int knn_k = 2) {
    EXPECT_EQ(dener_world_config_default(&cfg, sizeof cfg), DENER_OK);
    cfg.n_pursuers = np;
    cfg.n_evaders = ne;
    cfg.n_obstacles = no;
    cfg.arena_half_size = L;
    cfg.protocol = protocol;
    cfg.knn_k = knn_k;
    EXPECT_EQ(dener_world_create(&cfg, &w), DENER_OK) << dener_last_error();
  }
  ~World() { dener_world_destroy(w); }
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  int n_agents() const { return cfg.n_pursuers + cfg.n_evaders; }

  void place(const std::vector<double>& agents, const std::vector<double>& obstacles = {}) {
    ASSERT_EQ(agents.size(), static_cast<size_t>(2 * n_agents()));
    ASSERT_EQ(obstacles.size(), static_cast<size_t>(2 * cfg.n_obstacles));
    ASSERT_EQ(dener_world_state_set(w, agents.data(), agents.size(), nullptr, 0,
                                    obstacles.empty() ? nullptr : obstacles.data(), obstacles.size()),
              DENER_OK)
        << dener_last_error();
  }
};

dener_render_options defaults() {
  dener_render_options o;
  EXPECT_EQ(dener_render_options_default(&o, sizeof o), DENER_OK);
  return o;
}

// The geometry of render.h, computed here independently of the library.
struct Map {
  int W, H, m;
  double h, s, cx, cy;
  Map(const dener_render_options& o, double arena_half_size) {
    W = o.width;
    H = o.height;
    m = o.margin;
    h = o.view_half_size > 0 ? o.view_half_size : 1.1 * arena_half_size;
    s = (std::min(W, H) - 2.0 * m) / (2.0 * h);
    cx = o.view_center[0];
    cy = o.view_center[1];
  }
  double uf(double x) const { return (W - 1) / 2.0 + s * (x - cx); }
  double vf(double y) const { return (H - 1) / 2.0 - s * (y - cy); }
  int u(double x) const { return static_cast<int>(std::lround(uf(x))); }
  int v(double y) const { return static_cast<int>(std::lround(vf(y))); }
};

struct Image {
  int W = 0, H = 0;
  std::vector<uint8_t> px;
  Image(int w, int h) : W(w), H(h), px(static_cast<size_t>(w) * h * 3, 0) {}
  Rgb at(int u, int v) const {
    EXPECT_TRUE(u >= 0 && u < W && v >= 0 && v < H) << "pixel (" << u << ", " << v << ") is off the image";
    if (u < 0 || u >= W || v < 0 || v >= H) return {-1, -1, -1};
    const size_t k = (static_cast<size_t>(v) * W + u) * 3;
    return {px[k], px[k + 1], px[k + 2]};
  }
};

Rgb rgb(const uint8_t c[3]) { return {c[0], c[1], c[2]}; }

int dist(const Rgb& a, const Rgb& b) {
  return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
}

// The smallest distance to `c` among the 3 x 3 pixels around (u, v): robust to where an
// anti-aliased outline's centre falls between pixels.
int near(const Image& img, int u, int v, const Rgb& c) {
  int best = 1 << 20;
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) best = std::min(best, dist(img.at(u + du, v + dv), c));
  return best;
}

std::string str(const Rgb& c) {
  return "(" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) + ")";
}

Image snapshot(const World& w, const dener_render_options& o) {
  Image img(o.width, o.height);
  EXPECT_EQ(dener_render_snapshot_rgb(w.w, &o, img.px.data(), img.px.size()), DENER_OK) << dener_render_last_error();
  return img;
}

std::vector<char> file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() /
            ("dener_render_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Counts frames by decoding them all.
int count_frames(const std::string& path, int api, cv::Size* size = nullptr) {
  cv::VideoCapture cap(path, api);
  if (!cap.isOpened()) return -1;
  int n = 0;
  cv::Mat frame;
  while (cap.read(frame) && !frame.empty()) {
    if (size) *size = frame.size();
    ++n;
  }
  return n;
}

// ----- environment ---------------------------------------------------------------------------

TEST(RenderEnvironment, RunsWithoutADisplay) {
  // ctest unsets DISPLAY for these tests; the renderer must work with no display at all.
  const char* display = std::getenv("DISPLAY");
  EXPECT_TRUE(display == nullptr || *display == '\0') << "DISPLAY=" << display;
  World w(3, 1, 2, 1.0, DENER_PROTOCOL_KNN);
  const dener_render_options o = defaults();
  Image img = snapshot(w, o);
  EXPECT_EQ(img.at(0, 0), rgb(o.background_rgb));
}

TEST(RenderVersion, AbiVersion) { EXPECT_EQ(dener_render_abi_version(), DENER_RENDER_ABI_VERSION); }

// ----- options and layout --------------------------------------------------------------------

TEST(RenderOptions, Defaults) {
  const dener_render_options o = defaults();
  EXPECT_EQ(o.struct_size, sizeof o);
  EXPECT_EQ(o.width, 800);
  EXPECT_EQ(o.height, 800);
  EXPECT_EQ(o.view_half_size, 0.0);
  EXPECT_EQ(o.title, nullptr);
  EXPECT_EQ(rgb(o.pursuer_rgb), (Rgb{214, 39, 40}));
  EXPECT_EQ(rgb(o.evader_rgb), (Rgb{44, 160, 44}));
  EXPECT_EQ(rgb(o.obstacle_rgb), (Rgb{128, 128, 128}));
  EXPECT_EQ(rgb(o.background_rgb), (Rgb{255, 255, 255}));
  EXPECT_EQ(dener_render_options_validate(&o), DENER_OK) << dener_render_last_error();
  EXPECT_STREQ(dener_render_last_error(), "");
}

TEST(RenderOptions, LayoutMatchesTheDocumentedGeometry) {
  for (double L : {1.0, 5.0, 0.3}) {
    World w(3, 1, 2, L, DENER_PROTOCOL_KNN);
    dener_render_options o = defaults();
    o.width = 640;
    o.height = 480;
    o.margin = 40;
    const Map map(o, L);
    dener_render_layout lay;
    lay.struct_size = sizeof lay;
    ASSERT_EQ(dener_render_layout_get(w.w, &o, &lay), DENER_OK) << dener_render_last_error();
    EXPECT_DOUBLE_EQ(lay.view_half_size, 1.1 * L);
    EXPECT_DOUBLE_EQ(lay.pixels_per_metre, map.s);
    EXPECT_DOUBLE_EQ(lay.center_col, 319.5);
    EXPECT_DOUBLE_EQ(lay.center_row, 239.5);
    EXPECT_EQ(lay.scale_bar_col, 40);
    EXPECT_EQ(lay.scale_bar_row, 480 - 1 - 20);
  }
}

// ----- snapshots: colours, positions, sizes --------------------------------------------------

TEST(RenderSnapshot, BodiesAreTheirColoursAtTheirPositions) {
  World w(1, 1, 1, 1.0, DENER_PROTOCOL_KNN);
  const double px = -0.5, py = 0.3, ex = 0.4, ey = -0.4, ox = 0.3, oy = 0.5;
  w.place({px, py, ex, ey}, {ox, oy});
  const dener_render_options o = defaults();
  const Map map(o, 1.0);
  const Image img = snapshot(w, o);

  EXPECT_EQ(img.at(map.u(px), map.v(py)), rgb(o.pursuer_rgb));
  EXPECT_EQ(img.at(map.u(ex), map.v(ey)), rgb(o.evader_rgb));
  EXPECT_EQ(img.at(map.u(ox), map.v(oy)), rgb(o.obstacle_rgb));
  // Nothing at (-0.7, -0.7) (the edge pursuer-evader runs far from it): background.
  EXPECT_EQ(img.at(map.u(-0.7), map.v(-0.7)), rgb(o.background_rgb));
  EXPECT_EQ(img.at(map.u(0.8), map.v(0.0)), rgb(o.background_rgb));

  // The world's y axis points up: the pursuer (y = 0.3) is above the centre row, the evader
  // (y = -0.4) below it.
  EXPECT_LT(map.v(py), (o.height - 1) / 2.0);
  EXPECT_GT(map.v(ey), (o.height - 1) / 2.0);

  // True size: the obstacle (r = 0.2 m) covers 0.9 r from its centre and not 1.1 r.
  const double r = w.cfg.obstacle_radius;
  for (const auto& [dx, dy] : std::vector<std::pair<double, double>>{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
    EXPECT_EQ(img.at(map.u(ox + 0.9 * r * dx), map.v(oy + 0.9 * r * dy)), rgb(o.obstacle_rgb));
    EXPECT_EQ(img.at(map.u(ox + 1.1 * r * dx), map.v(oy + 1.1 * r * dy)), rgb(o.background_rgb));
  }
  // ... and so does the pursuer (r = 0.075 m), away from its edge to the evader.
  const double rp = w.cfg.pursuer_radius;
  EXPECT_EQ(img.at(map.u(px - 0.8 * rp), map.v(py)), rgb(o.pursuer_rgb));
  EXPECT_EQ(img.at(map.u(px - 1.3 * rp), map.v(py)), rgb(o.background_rgb));
}

TEST(RenderSnapshot, ColoursAndViewFollowTheOptions) {
  World w(1, 1, 1, 1.0, DENER_PROTOCOL_NONE);
  w.place({1.0, 1.0, 1.5, 1.2}, {0.8, 1.6});
  dener_render_options o = defaults();
  o.width = 300;
  o.height = 200;
  o.margin = 10;
  o.view_half_size = 1.0;
  o.view_center[0] = 1.2;
  o.view_center[1] = 1.2;
  const uint8_t p[3] = {10, 20, 200}, e[3] = {250, 200, 0}, g[3] = {90, 60, 30}, bg[3] = {240, 240, 220};
  std::memcpy(o.pursuer_rgb, p, 3);
  std::memcpy(o.evader_rgb, e, 3);
  std::memcpy(o.obstacle_rgb, g, 3);
  std::memcpy(o.background_rgb, bg, 3);
  const Map map(o, 1.0);
  const Image img = snapshot(w, o);
  EXPECT_EQ(img.at(map.u(1.0), map.v(1.0)), rgb(p));
  EXPECT_EQ(img.at(map.u(1.5), map.v(1.2)), rgb(e));
  EXPECT_EQ(img.at(map.u(0.8), map.v(1.6)), rgb(g));
  EXPECT_EQ(img.at(map.u(1.8), map.v(0.5)), rgb(bg));
}

TEST(RenderSnapshot, ScaleBarHasTheRightLength) {
  // Arena half-sizes and the bar each should give: the largest 1/2/5 x 10^k metres not above
  // a quarter of the view width 2 * 1.1 L.
  const std::vector<std::pair<double, double>> cases = {{1.0, 0.5}, {5.0, 2.0}, {0.3, 0.1}, {20.0, 10.0}};
  for (const auto& [L, metres] : cases) {
    for (const auto& [W, H] : std::vector<std::pair<int, int>>{{800, 800}, {500, 380}}) {
      World w(3, 1, 2, L, DENER_PROTOCOL_KNN);
      // Keep everything away from the bottom band.
      w.place({0, 0, 0.1 * L, 0, 0, 0.1 * L, -0.1 * L, 0}, {0.5 * L, 0.5 * L, -0.5 * L, 0.5 * L});
      dener_render_options o = defaults();
      o.width = W;
      o.height = H;
      o.margin = 48;
      const Map map(o, L);
      const int expected = static_cast<int>(std::lround(map.s * metres));
      const int row = H - 1 - o.margin / 2, col = o.margin;
      const Image img = snapshot(w, o);
      const Rgb dark = rgb(o.text_rgb);
      EXPECT_EQ(img.at(col - 1, row), rgb(o.background_rgb)) << "L = " << L;
      int n = 0;
      while (col + n < W && img.at(col + n, row) == dark) ++n;
      EXPECT_EQ(n, expected) << "L = " << L << ", " << W << "x" << H << ": the bar of " << metres << " m";

      dener_render_layout lay;
      lay.struct_size = sizeof lay;
      ASSERT_EQ(dener_render_layout_get(w.w, &o, &lay), DENER_OK);
      EXPECT_DOUBLE_EQ(lay.scale_bar_metres, metres);
      EXPECT_EQ(lay.scale_bar_pixels, expected);
    }
  }
}

TEST(RenderSnapshot, NoScaleBarWhenOff) {
  World w(3, 1, 2, 1.0, DENER_PROTOCOL_KNN);
  dener_render_options o = defaults();
  o.show_scale_bar = 0;
  o.show_legend = 0;
  const Image img = snapshot(w, o);
  const int row = o.height - 1 - o.margin / 2;
  for (int u = 0; u < o.width; ++u) ASSERT_EQ(img.at(u, row), rgb(o.background_rgb)) << "column " << u;
}

// Unordered neighbour pairs, as the library reports them.
std::set<std::pair<int, int>> neighbour_pairs(const World& w) {
  std::vector<int32_t> offsets(static_cast<size_t>(w.n_agents()) + 1);
  size_t n = 0;
  EXPECT_EQ(dener_world_neighbours_get(w.w, offsets.data(), offsets.size(), nullptr, 0, &n), DENER_OK);
  std::vector<int32_t> idx(n);
  if (n) {
    EXPECT_EQ(dener_world_neighbours_get(w.w, offsets.data(), offsets.size(), idx.data(), idx.size(), nullptr), DENER_OK);
  }
  std::set<std::pair<int, int>> pairs;
  for (int i = 0; i < w.n_agents(); ++i)
    for (int k = offsets[i]; k < offsets[i + 1]; ++k) pairs.insert({std::min(i, idx[k]), std::max(i, idx[k])});
  return pairs;
}

TEST(RenderSnapshot, EdgesOnlyBetweenNeighbours) {
  // Three far-apart agents, kNN with k = 1: A and B are each other's nearest; C is far from
  // both, nearer B than A, so A-C is never an edge.
  World w(2, 1, 0, 1.0, DENER_PROTOCOL_KNN, 1);
  const double P[3][2] = {{-0.8, -0.5}, {-0.2, -0.5}, {0.7, 0.6}};
  w.place({P[0][0], P[0][1], P[1][0], P[1][1], P[2][0], P[2][1]});
  const auto pairs = neighbour_pairs(w);
  ASSERT_TRUE(pairs.count({0, 1})) << "A and B must be neighbours";
  ASSERT_FALSE(pairs.count({0, 2})) << "A and C must not be neighbours";

  dener_render_options o = defaults();
  o.highlight_evader = 0;
  o.line_thickness = 3;
  const Map map(o, 1.0);
  const Image img = snapshot(w, o);
  const Rgb edge = rgb(o.edge_rgb), bg = rgb(o.background_rgb);
  const auto mid = [&](int i, int j) {
    return img.at(map.u((P[i][0] + P[j][0]) / 2), map.v((P[i][1] + P[j][1]) / 2));
  };
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) {
      const Rgb c = mid(i, j);
      if (pairs.count({i, j}))
        EXPECT_LT(dist(c, edge), 30) << "the midpoint of neighbours " << i << "-" << j << " is " << str(c);
      else
        EXPECT_EQ(c, bg) << "the midpoint of non-neighbours " << i << "-" << j << " is " << str(c);
    }

  // show_edges = 0: no edges at all.
  o.show_edges = 0;
  const Image plain = snapshot(w, o);
  EXPECT_EQ(plain.at(map.u(-0.5), map.v(-0.5)), bg);

  // No network: no edges either.
  World none(2, 1, 0, 1.0, DENER_PROTOCOL_NONE);
  none.place({P[0][0], P[0][1], P[1][0], P[1][1], P[2][0], P[2][1]});
  o.show_edges = 1;
  EXPECT_EQ(snapshot(none, o).at(map.u(-0.5), map.v(-0.5)), bg);
}

TEST(RenderSnapshot, CrCirclesHaveRadiusDcr) {
  World w(1, 1, 0, 1.0, DENER_PROTOCOL_CR);
  const double x0 = -0.3, y0 = 0.2;
  w.place({x0, y0, 0.9, 0.9});
  dener_render_options o = defaults();
  o.show_edges = 0;
  o.show_arena = 0;
  const Map map(o, 1.0);
  const double d = w.cfg.d_cr;
  ASSERT_LT(d, 1.2);
  ASSERT_LT(map.v(y0 - 1.1 * d), o.height - o.margin) << "the test's points must lie in the view";
  const Image img = snapshot(w, o);
  const Rgb bg = rgb(o.background_rgb);
  // Just inside the circle the coverage is tinted; just outside it is background; on the
  // circle the outline is drawn.
  EXPECT_NE(img.at(map.u(x0), map.v(y0 - 0.9 * d)), bg);
  EXPECT_EQ(img.at(map.u(x0), map.v(y0 - 1.1 * d)), bg);
  EXPECT_LT(img.at(map.u(x0), map.v(y0 - d))[1], img.at(map.u(x0), map.v(y0 - 0.9 * d))[1]);
  // Without the option, nothing there.
  o.show_cr_circles = 0;
  EXPECT_EQ(snapshot(w, o).at(map.u(x0), map.v(y0 - 0.9 * d)), bg);
}

TEST(RenderSnapshot, SameInputGivesIdenticalOutput) {
  World w(5, 1, 2, 1.0, DENER_PROTOCOL_CR);
  dener_render_options o = defaults();
  o.title = "CR-DeNeR, 2 m x 2 m";
  const Image a = snapshot(w, o), b = snapshot(w, o);
  EXPECT_TRUE(a.px == b.px);

  TempDir dir;
  const std::string p1 = (dir / "a.png").string(), p2 = (dir / "b.png").string();
  ASSERT_EQ(dener_render_snapshot_png(w.w, &o, p1.c_str()), DENER_OK) << dener_render_last_error();
  ASSERT_EQ(dener_render_snapshot_png(w.w, &o, p2.c_str()), DENER_OK) << dener_render_last_error();
  const auto f1 = file_bytes(p1), f2 = file_bytes(p2);
  ASSERT_GT(f1.size(), 8u);
  EXPECT_TRUE(f1 == f2) << "PNG files differ";
  EXPECT_EQ(std::memcmp(f1.data(), "\x89PNG\r\n\x1a\n", 8), 0);
  // The file holds the same pixels as the buffer.
  cv::Mat png = cv::imread(p1, cv::IMREAD_COLOR);
  ASSERT_EQ(png.cols, o.width);
  ASSERT_EQ(png.rows, o.height);
  bool same = true;
  for (int v = 0; v < png.rows && same; ++v)
    for (int u = 0; u < png.cols && same; ++u) {
      const cv::Vec3b bgr = png.at<cv::Vec3b>(v, u);
      same = a.at(u, v) == Rgb{bgr[2], bgr[1], bgr[0]};
    }
  EXPECT_TRUE(same) << "the PNG's pixels differ from the RGB buffer's";
  // No temporary files are left next to it.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir.path())) (void)entry, ++files;
  EXPECT_EQ(files, 2);

  // A different title changes the pixels (the title is drawn).
  o.title = "another title";
  EXPECT_FALSE(snapshot(w, o).px == a.px);
}

// ----- recorder: trajectory and video --------------------------------------------------------

// A pursuer moving left to right along y = -0.5 and an evader along y = +0.5, K frames.
void record_lines(World& w, dener_render_recorder* rec, int K) {
  for (int k = 0; k < K; ++k) {
    const double x = -0.6 + 1.2 * k / (K - 1);
    w.place({x, -0.5, x, 0.5});
    ASSERT_EQ(dener_render_recorder_capture(rec, w.w), DENER_OK) << dener_render_last_error();
  }
}

TEST(RenderRecorder, TrajectoryHasFadingTailsAndMarkers) {
  World w(1, 1, 0, 1.0, DENER_PROTOCOL_KNN);
  dener_render_options o = defaults();
  o.highlight_evader = 0;
  o.show_arena = 0;
  o.line_thickness = 3;
  dener_render_recorder* rec = nullptr;
  ASSERT_EQ(dener_render_recorder_create(w.w, &o, &rec), DENER_OK) << dener_render_last_error();
  record_lines(w, rec, 21);
  int64_t n = 0;
  ASSERT_EQ(dener_render_recorder_frame_count_get(rec, &n), DENER_OK);
  EXPECT_EQ(n, 21);

  Image img(o.width, o.height);
  ASSERT_EQ(dener_render_recorder_trajectory_rgb(rec, img.px.data(), img.px.size()), DENER_OK)
      << dener_render_last_error();
  const Map map(o, 1.0);
  const Rgb bg = rgb(o.background_rgb), red = rgb(o.pursuer_rgb), green = rgb(o.evader_rgb);

  // The tail: pixels along the paths differ from the background and have the agent's hue.
  for (double x : {-0.45, -0.2, 0.0, 0.2, 0.35}) {
    const Rgb p = img.at(map.u(x), map.v(-0.5)), e = img.at(map.u(x), map.v(0.5));
    EXPECT_NE(p, bg) << "pursuer tail at x = " << x;
    EXPECT_GT(p[0] - p[1], 20) << "pursuer tail at x = " << x << " is " << str(p);
    EXPECT_NE(e, bg) << "evader tail at x = " << x;
    EXPECT_GT(e[1] - e[0], 20) << "evader tail at x = " << x << " is " << str(e);
  }
  // Older is lighter: nearer the start the tail is closer to the background.
  const Rgb old_p = img.at(map.u(-0.4), map.v(-0.5)), new_p = img.at(map.u(0.4), map.v(-0.5));
  EXPECT_GT(dist(old_p, red), dist(new_p, red) + 40) << str(old_p) << " vs " << str(new_p);
  // ... and thinner: count the tail's pixels across the path.
  const auto thickness = [&](double x) {
    int t = 0;
    for (int v = map.v(-0.5) - 20; v <= map.v(-0.5) + 20; ++v) t += img.at(map.u(x), v) != bg;
    return t;
  };
  EXPECT_LT(thickness(-0.4), thickness(0.4));

  // Start markers are hollow rings of the body's radius: the ring is in full colour, the
  // centre (crossed only by the oldest, lightest tail) is not.
  const double rp = w.cfg.pursuer_radius, re = w.cfg.evader_radius;
  EXPECT_LT(near(img, map.u(-0.6), map.v(-0.5 + rp), red), 40);
  EXPECT_LT(near(img, map.u(-0.6), map.v(-0.5 - rp), red), 40);
  EXPECT_GT(dist(img.at(map.u(-0.6), map.v(-0.5 + 0.4 * rp)), red), 150);
  EXPECT_LT(near(img, map.u(-0.6), map.v(0.5 + re), green), 40);
  EXPECT_GT(dist(img.at(map.u(-0.6), map.v(0.5 + 0.4 * re)), green), 150);
  // End markers are filled discs.
  EXPECT_EQ(img.at(map.u(0.6), map.v(-0.5)), red);
  EXPECT_EQ(img.at(map.u(0.6), map.v(-0.5 + 0.6 * rp)), red);
  EXPECT_EQ(img.at(map.u(0.6), map.v(0.5)), green);
  // Far from both paths: background.
  EXPECT_EQ(img.at(map.u(0.0), map.v(0.0)), bg);

  // The same recorder draws the same image again, and the PNG is byte-identical too.
  Image again(o.width, o.height);
  ASSERT_EQ(dener_render_recorder_trajectory_rgb(rec, again.px.data(), again.px.size()), DENER_OK);
  EXPECT_TRUE(img.px == again.px);
  TempDir dir;
  const std::string t1 = (dir / "t1.png").string(), t2 = (dir / "t2.png").string();
  ASSERT_EQ(dener_render_recorder_trajectory_png(rec, t1.c_str()), DENER_OK) << dener_render_last_error();
  ASSERT_EQ(dener_render_recorder_trajectory_png(rec, t2.c_str()), DENER_OK);
  EXPECT_TRUE(file_bytes(t1) == file_bytes(t2));
  dener_render_recorder_destroy(rec);
}

TEST(RenderRecorder, NoTailAcrossAnEpisodeChange) {
  World w(1, 1, 0, 1.0, DENER_PROTOCOL_KNN);
  dener_render_options o = defaults();
  o.highlight_evader = 0;
  dener_render_recorder* rec = nullptr;
  ASSERT_EQ(dener_render_recorder_create(w.w, &o, &rec), DENER_OK);
  w.place({-0.6, -0.5, -0.6, 0.5});
  ASSERT_EQ(dener_render_recorder_capture(rec, w.w), DENER_OK);
  ASSERT_EQ(dener_world_reset(w.w), DENER_OK);  // episode 1
  w.place({0.6, -0.5, 0.6, 0.5});
  ASSERT_EQ(dener_render_recorder_capture(rec, w.w), DENER_OK);
  Image img(o.width, o.height);
  ASSERT_EQ(dener_render_recorder_trajectory_rgb(rec, img.px.data(), img.px.size()), DENER_OK);
  const Map map(o, 1.0);
  EXPECT_EQ(img.at(map.u(0.0), map.v(-0.5)), rgb(o.background_rgb));
  EXPECT_EQ(img.at(map.u(0.0), map.v(0.5)), rgb(o.background_rgb));
  dener_render_recorder_destroy(rec);
}

TEST(RenderRecorder, FramesAreTheStoredStates) {
  World w(3, 1, 2, 1.0, DENER_PROTOCOL_KNN);
  const dener_render_options o = defaults();
  dener_render_recorder* rec = nullptr;
  ASSERT_EQ(dener_render_recorder_create(w.w, &o, &rec), DENER_OK);
  const Image first = snapshot(w, o);
  ASSERT_EQ(dener_render_recorder_capture(rec, w.w), DENER_OK);
  const std::vector<double> act(8, 0.7);
  for (int k = 0; k < 5; ++k) ASSERT_EQ(dener_world_step(w.w, act.data(), act.size()), DENER_OK);
  ASSERT_EQ(dener_render_recorder_capture(rec, w.w), DENER_OK);
  const Image last = snapshot(w, o);
  Image f0(o.width, o.height), f1(o.width, o.height);
  ASSERT_EQ(dener_render_recorder_frame_rgb(rec, 0, f0.px.data(), f0.px.size()), DENER_OK);
  ASSERT_EQ(dener_render_recorder_frame_rgb(rec, 1, f1.px.data(), f1.px.size()), DENER_OK);
  EXPECT_TRUE(f0.px == first.px) << "frame 0 is not the state captured first";
  EXPECT_TRUE(f1.px == last.px);
  EXPECT_FALSE(f0.px == f1.px);
  EXPECT_EQ(dener_render_recorder_frame_rgb(rec, 2, f0.px.data(), f0.px.size()), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(dener_render_recorder_frame_rgb(rec, -1, f0.px.data(), f0.px.size()), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(dener_render_recorder_clear(rec), DENER_OK);
  int64_t n = -1;
  ASSERT_EQ(dener_render_recorder_frame_count_get(rec, &n), DENER_OK);
  EXPECT_EQ(n, 0);
  dener_render_recorder_destroy(rec);
}

class RenderVideo : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(dener_render_recorder_create(world.w, &opts, &rec), DENER_OK) << dener_render_last_error();
    const std::vector<double> act(8, 0.5);
    for (int k = 0; k < kFrames; ++k) {
      ASSERT_EQ(dener_render_recorder_capture(rec, world.w), DENER_OK);
      ASSERT_EQ(dener_world_step(world.w, act.data(), act.size()), DENER_OK);
    }
  }
  void TearDown() override { dener_render_recorder_destroy(rec); }

  static constexpr int kFrames = 12;
  World world{3, 1, 2, 1.0, DENER_PROTOCOL_KNN};
  dener_render_options opts = [] {
    dener_render_options o = defaults();
    o.width = 320;
    o.height = 240;
    o.margin = 24;
    o.title = "video";
    return o;
  }();
  dener_render_recorder* rec = nullptr;
  TempDir dir;
};

TEST_F(RenderVideo, AviMjpgAlwaysWorks) {
  const std::string path = (dir / "episode.avi").string();
  int32_t format = 0;
  ASSERT_EQ(dener_render_recorder_video(rec, path.c_str(), 10.0, &format), DENER_OK) << dener_render_last_error();
  EXPECT_EQ(format, DENER_VIDEO_AVI_MJPG);
  cv::Size size;
  EXPECT_EQ(count_frames(path, cv::CAP_OPENCV_MJPEG, &size), kFrames);
  EXPECT_EQ(size, cv::Size(320, 240));
}

TEST_F(RenderVideo, Mp4WhereFfmpegAllowsElseAvi) {
  int32_t mp4 = -1;
  ASSERT_EQ(dener_render_video_mp4_supported_get(&mp4), DENER_OK);
  ASSERT_TRUE(mp4 == 0 || mp4 == 1);
  const char* no_ffmpeg = std::getenv("OPENCV_VIDEOIO_PRIORITY_FFMPEG");
  if (no_ffmpeg && std::string(no_ffmpeg) == "0") {
    EXPECT_EQ(mp4, 0) << "FFmpeg is disabled for this run";
  }
  std::cout << "[          ] MP4 through FFmpeg: " << (mp4 ? "yes" : "no, MJPG AVI instead") << "\n";

  const std::string path = (dir / "episode.mp4").string();
  int32_t format = 0;
  ASSERT_EQ(dener_render_recorder_video(rec, path.c_str(), 10.0, &format), DENER_OK) << dener_render_last_error();
  if (mp4) {
    EXPECT_EQ(format, DENER_VIDEO_MP4);
    ASSERT_TRUE(fs::exists(path));
    EXPECT_EQ(count_frames(path, cv::CAP_FFMPEG), kFrames);
    EXPECT_FALSE(fs::exists(dir / "episode.avi"));
  } else {
    EXPECT_EQ(format, DENER_VIDEO_AVI_MJPG);
    EXPECT_FALSE(fs::exists(path)) << "no file is left at the .mp4 path";
    const std::string avi = (dir / "episode.avi").string();
    ASSERT_TRUE(fs::exists(avi));
    EXPECT_EQ(count_frames(avi, cv::CAP_OPENCV_MJPEG), kFrames);
  }
}

TEST_F(RenderVideo, OddSizesArePadded) {
  dener_render_options o = opts;
  o.width = 201;
  o.height = 151;
  dener_render_recorder* odd = nullptr;
  ASSERT_EQ(dener_render_recorder_create(world.w, &o, &odd), DENER_OK);
  for (int k = 0; k < 3; ++k) ASSERT_EQ(dener_render_recorder_capture(odd, world.w), DENER_OK);
  const std::string path = (dir / "odd.avi").string();
  ASSERT_EQ(dener_render_recorder_video(odd, path.c_str(), 5.0, nullptr), DENER_OK) << dener_render_last_error();
  cv::Size size;
  EXPECT_EQ(count_frames(path, cv::CAP_OPENCV_MJPEG, &size), 3);
  EXPECT_EQ(size, cv::Size(202, 152));
  dener_render_recorder_destroy(odd);
}

TEST_F(RenderVideo, Errors) {
  int32_t format = 12345;
  const std::string mkv = (dir / "x.mkv").string();
  EXPECT_EQ(dener_render_recorder_video(rec, mkv.c_str(), 10.0, &format), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(dener_render_last_error()).find(".mp4 or .avi"), std::string::npos)
      << dener_render_last_error();
  EXPECT_EQ(format, 12345) << "outputs are untouched on error";
  const std::string avi = (dir / "x.avi").string();
  for (double fps : {0.0, -1.0, std::nan(""), 1e9})
    EXPECT_EQ(dener_render_recorder_video(rec, avi.c_str(), fps, nullptr), DENER_ERR_INVALID_ARGUMENT) << fps;
  EXPECT_EQ(dener_render_recorder_video(rec, nullptr, 10.0, nullptr), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(dener_render_recorder_video(nullptr, avi.c_str(), 10.0, nullptr), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(dener_render_recorder_video(rec, "/nonexistent/dir/x.avi", 10.0, nullptr), DENER_ERR_IO);
  EXPECT_NE(std::string(dener_render_last_error()).find("/nonexistent/dir/x.avi"), std::string::npos);
  EXPECT_EQ(dener_render_recorder_video(rec, "/nonexistent/dir/x.mp4", 10.0, nullptr), DENER_ERR_IO);
  EXPECT_FALSE(fs::exists(avi));
  // An empty recorder has nothing to write.
  ASSERT_EQ(dener_render_recorder_clear(rec), DENER_OK);
  EXPECT_EQ(dener_render_recorder_video(rec, avi.c_str(), 10.0, nullptr), DENER_ERR_STATE);
  EXPECT_NE(std::string(dener_render_last_error()).find("no frames"), std::string::npos);
  EXPECT_EQ(dener_render_recorder_trajectory_png(rec, (dir / "t.png").string().c_str()), DENER_ERR_STATE);
  std::vector<uint8_t> buf(static_cast<size_t>(opts.width) * opts.height * 3);
  EXPECT_EQ(dener_render_recorder_trajectory_rgb(rec, buf.data(), buf.size()), DENER_ERR_STATE);
}

// ----- errors --------------------------------------------------------------------------------

void expect_error(dener_status got, dener_status want, const std::string& needle) {
  EXPECT_EQ(got, want) << dener_status_name(got) << ": " << dener_render_last_error();
  const std::string msg = dener_render_last_error();
  EXPECT_FALSE(msg.empty());
  EXPECT_NE(msg.find(needle), std::string::npos) << "message: " << msg;
}

TEST(RenderErrors, BadOptions) {
  World w(3, 1, 2, 1.0, DENER_PROTOCOL_KNN);
  std::vector<uint8_t> buf(16 * 16 * 3);
  const auto with = [&](auto change) {
    dener_render_options o = defaults();
    change(o);
    return dener_render_snapshot_rgb(w.w, &o, buf.data(), buf.size());
  };
  expect_error(with([](dener_render_options& o) { o.width = 0; }), DENER_ERR_INVALID_ARGUMENT, "width");
  expect_error(with([](dener_render_options& o) { o.height = 0; }), DENER_ERR_INVALID_ARGUMENT, "height");
  expect_error(with([](dener_render_options& o) { o.width = 100000; }), DENER_ERR_INVALID_ARGUMENT, "width");
  expect_error(with([](dener_render_options& o) { o.width = -5; }), DENER_ERR_INVALID_ARGUMENT, "width");
  expect_error(with([](dener_render_options& o) { o.margin = 400; }), DENER_ERR_INVALID_ARGUMENT, "margin");
  expect_error(with([](dener_render_options& o) { o.view_half_size = std::nan(""); }), DENER_ERR_INVALID_ARGUMENT,
               "view_half_size");
  expect_error(with([](dener_render_options& o) { o.view_half_size = -1; }), DENER_ERR_INVALID_ARGUMENT,
               "view_half_size");
  expect_error(with([](dener_render_options& o) { o.view_center[1] = INFINITY; }), DENER_ERR_INVALID_ARGUMENT,
               "view_center");
  expect_error(with([](dener_render_options& o) { o.show_edges = 2; }), DENER_ERR_INVALID_ARGUMENT, "show_edges");
  expect_error(with([](dener_render_options& o) { o.line_thickness = 0; }), DENER_ERR_INVALID_ARGUMENT,
               "line_thickness");
  expect_error(with([](dener_render_options& o) { o.font_scale = 0; }), DENER_ERR_INVALID_ARGUMENT, "font_scale");
  expect_error(with([](dener_render_options& o) { o.struct_size = 12; }), DENER_ERR_STRUCT_SIZE, "struct_size");
  std::string long_title(2000, 'x');
  expect_error(with([&](dener_render_options& o) { o.title = long_title.c_str(); }), DENER_ERR_INVALID_ARGUMENT,
               "title");

  dener_render_options o;
  expect_error(dener_render_options_default(&o, sizeof o - 1), DENER_ERR_STRUCT_SIZE, "struct_size");
  expect_error(dener_render_options_default(nullptr, sizeof o), DENER_ERR_NULL_POINTER, "opts");
  o = defaults();
  o.width = 0;
  expect_error(dener_render_options_validate(&o), DENER_ERR_INVALID_ARGUMENT, "width");
  expect_error(dener_render_options_validate(nullptr), DENER_ERR_NULL_POINTER, "opts");

  // A bad option is found before any file is touched.
  TempDir dir;
  const std::string path = (dir / "bad.png").string();
  o = defaults();
  o.width = 0;
  expect_error(dener_render_snapshot_png(w.w, &o, path.c_str()), DENER_ERR_INVALID_ARGUMENT, "width");
  EXPECT_FALSE(fs::exists(path));
}

TEST(RenderErrors, NullWorldPathAndBuffers) {
  World w(3, 1, 2, 1.0, DENER_PROTOCOL_KNN);
  const dener_render_options o = defaults();
  std::vector<uint8_t> buf(static_cast<size_t>(o.width) * o.height * 3);
  TempDir dir;
  const std::string path = (dir / "x.png").string();

  expect_error(dener_render_snapshot_png(nullptr, &o, path.c_str()), DENER_ERR_NULL_POINTER, "world");
  expect_error(dener_render_snapshot_rgb(nullptr, &o, buf.data(), buf.size()), DENER_ERR_NULL_POINTER, "world");
  expect_error(dener_render_snapshot_png(w.w, &o, nullptr), DENER_ERR_NULL_POINTER, "path");
  expect_error(dener_render_snapshot_png(w.w, &o, ""), DENER_ERR_INVALID_ARGUMENT, "path");
  expect_error(dener_render_snapshot_rgb(w.w, &o, nullptr, buf.size()), DENER_ERR_NULL_POINTER, "rgb");
  expect_error(dener_render_snapshot_rgb(w.w, &o, buf.data(), buf.size() - 1), DENER_ERR_BUFFER_TOO_SMALL, "rgb");
  expect_error(dener_render_snapshot_rgb(w.w, &o, buf.data(), 0), DENER_ERR_BUFFER_TOO_SMALL, "rgb");

  dener_render_layout lay;
  lay.struct_size = sizeof lay;
  expect_error(dener_render_layout_get(nullptr, &o, &lay), DENER_ERR_NULL_POINTER, "world");
  expect_error(dener_render_layout_get(w.w, &o, nullptr), DENER_ERR_NULL_POINTER, "layout");
  lay.struct_size = 3;
  expect_error(dener_render_layout_get(w.w, &o, &lay), DENER_ERR_STRUCT_SIZE, "struct_size");

  dener_render_recorder* rec = reinterpret_cast<dener_render_recorder*>(&lay);
  expect_error(dener_render_recorder_create(nullptr, &o, &rec), DENER_ERR_NULL_POINTER, "world");
  EXPECT_EQ(rec, nullptr) << "*out is NULL on error";
  expect_error(dener_render_recorder_create(w.w, &o, nullptr), DENER_ERR_NULL_POINTER, "out");
  ASSERT_EQ(dener_render_recorder_create(w.w, nullptr, &rec), DENER_OK);  // NULL options: the defaults
  expect_error(dener_render_recorder_capture(rec, nullptr), DENER_ERR_NULL_POINTER, "world");
  expect_error(dener_render_recorder_capture(nullptr, w.w), DENER_ERR_NULL_POINTER, "rec");
  expect_error(dener_render_recorder_trajectory_png(rec, nullptr), DENER_ERR_NULL_POINTER, "path");
  expect_error(dener_render_recorder_frame_count_get(rec, nullptr), DENER_ERR_NULL_POINTER, "n_frames");
  expect_error(dener_render_recorder_frame_count_get(nullptr, nullptr), DENER_ERR_NULL_POINTER, "rec");
  expect_error(dener_render_video_mp4_supported_get(nullptr), DENER_ERR_NULL_POINTER, "supported");

  // A world of another shape is refused and the recorder is unchanged.
  World other(4, 1, 2, 1.0, DENER_PROTOCOL_KNN);
  ASSERT_EQ(dener_render_recorder_capture(rec, w.w), DENER_OK);
  expect_error(dener_render_recorder_capture(rec, other.w), DENER_ERR_INVALID_ARGUMENT, "pursuers");
  int64_t n = 0;
  ASSERT_EQ(dener_render_recorder_frame_count_get(rec, &n), DENER_OK);
  EXPECT_EQ(n, 1);
  std::vector<uint8_t> small(10);
  expect_error(dener_render_recorder_frame_rgb(rec, 0, small.data(), small.size()), DENER_ERR_BUFFER_TOO_SMALL, "rgb");
  expect_error(dener_render_recorder_trajectory_rgb(rec, small.data(), small.size()), DENER_ERR_BUFFER_TOO_SMALL,
               "rgb");
  expect_error(dener_render_recorder_trajectory_png(rec, "/nonexistent/dir/t.png"), DENER_ERR_IO,
               "/nonexistent/dir/t.png");
  dener_render_recorder_destroy(rec);
  dener_render_recorder_destroy(nullptr);  // a no-op
}

TEST(RenderErrors, UnwritablePath) {
  World w(3, 1, 2, 1.0, DENER_PROTOCOL_KNN);
  const dener_render_options o = defaults();
  expect_error(dener_render_snapshot_png(w.w, &o, "/nonexistent/dir/x.png"), DENER_ERR_IO, "/nonexistent/dir/x.png");
  EXPECT_NE(std::string(dener_render_last_error()).find("No such file or directory"), std::string::npos)
      << dener_render_last_error();
  EXPECT_FALSE(fs::exists("/nonexistent/dir/x.png"));
  // A directory where the file should be.
  TempDir dir;
  fs::create_directories(dir / "taken.png");
  expect_error(dener_render_snapshot_png(w.w, &o, (dir / "taken.png").string().c_str()), DENER_ERR_IO, "taken.png");
  // The next successful call clears the message.
  ASSERT_EQ(dener_render_snapshot_png(w.w, &o, (dir / "ok.png").string().c_str()), DENER_OK);
  EXPECT_STREQ(dener_render_last_error(), "");
}

TEST(RenderErrors, MessagesAreThreadLocal) {
  World w(3, 1, 2, 1.0, DENER_PROTOCOL_KNN);
  const dener_render_options o = defaults();
  ASSERT_EQ(dener_render_snapshot_png(w.w, &o, "/nonexistent/dir/x.png"), DENER_ERR_IO);
  const std::string mine = dener_render_last_error();
  std::string theirs = "unset";
  std::thread t([&] { theirs = dener_render_last_error(); });
  t.join();
  EXPECT_EQ(theirs, "");
  EXPECT_EQ(std::string(dener_render_last_error()), mine);
  // libdener's own error is not where render errors go.
  EXPECT_EQ(std::string(dener_last_error()).find("/nonexistent"), std::string::npos);
}

TEST(RenderSnapshot, FarAwayAndHugeThingsDoNotBreakDrawing) {
  // Agents kilometres outside the view, a tiny view and a giant CR range: still valid images.
  World w(2, 1, 1, 1.0, DENER_PROTOCOL_CR);
  w.place({1e7, -1e7, 0.0, 0.0, -3e6, 5.0}, {1e5, 1e5});
  dener_render_options o = defaults();
  const Image img = snapshot(w, o);
  const Map map(o, 1.0);
  EXPECT_EQ(img.at(map.u(0.0), map.v(0.0)), rgb(o.pursuer_rgb));
  o.view_half_size = 1e-6;
  (void)snapshot(w, o);
  o.view_half_size = 1e9;
  (void)snapshot(w, o);
}

}  // namespace
