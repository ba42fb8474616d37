// Options and reading a world through the C ABI.
#include <cmath>
#include <cstring>
#include <string>

#include "internal.hpp"

namespace dener::render {
namespace {
bool is_flag(int32_t v) { return v == 0 || v == 1; }

void check_flag(int32_t v, const char* name) {
  if (!is_flag(v))
    fail(DENER_ERR_INVALID_ARGUMENT, std::string("opts->") + name + " = " + std::to_string(v) + " must be 0 or 1");
}
}  // namespace

void check_dener(dener_status status, const char* call) {
  if (status != DENER_OK) fail(status, std::string(call) + " failed: " + dener_last_error());
}

// ----- options -------------------------------------------------------------------------------

dener_render_options default_options() {
  dener_render_options o;
  std::memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.width = 800;
  o.height = 800;
  o.margin = 56;
  o.view_half_size = 0.0;
  o.view_center[0] = 0.0;
  o.view_center[1] = 0.0;
  o.show_edges = 1;
  o.show_cr_circles = 1;
  o.show_scale_bar = 1;
  o.show_legend = 1;
  o.show_arena = 1;
  o.show_time = 1;
  o.highlight_evader = 1;
  o.line_thickness = 2;
  o.font_scale = 1.0;
  o.title = nullptr;
  const auto set = [](uint8_t* c, uint8_t r, uint8_t g, uint8_t b) {
    c[0] = r;
    c[1] = g;
    c[2] = b;
  };
  set(o.pursuer_rgb, 214, 39, 40);
  set(o.evader_rgb, 44, 160, 44);
  set(o.obstacle_rgb, 128, 128, 128);
  set(o.edge_rgb, 70, 90, 180);
  set(o.background_rgb, 255, 255, 255);
  set(o.text_rgb, 30, 30, 30);
  return o;
}

Options read_options(const dener_render_options* user) {
  Options out;
  out.c = default_options();
  if (user) out.c = boundary::read_sized(user, kOptionsV1Size, out.c, "opts");
  const dener_render_options& o = out.c;
  const auto range = [](int64_t v, int64_t lo, int64_t hi, const char* name) {
    if (v < lo || v > hi)
      fail(DENER_ERR_INVALID_ARGUMENT, std::string("opts->") + name + " = " + std::to_string(v) + " is outside " +
                                           std::to_string(lo) + " .. " + std::to_string(hi));
  };
  range(o.width, 16, 8192, "width");
  range(o.height, 16, 8192, "height");
  const int32_t min_side = o.width < o.height ? o.width : o.height;
  range(o.margin, 0, (min_side - 8) / 2, "margin");
  if (!std::isfinite(o.view_half_size) || o.view_half_size < 0)
    fail(DENER_ERR_INVALID_ARGUMENT, "opts->view_half_size = " + std::to_string(o.view_half_size) +
                                         " must be finite and >= 0 (0 = 1.1 times the arena half-size)");
  if (o.view_half_size > 1e9) fail(DENER_ERR_INVALID_ARGUMENT, "opts->view_half_size is above 1e9 metres");
  for (int k = 0; k < 2; ++k)
    if (!std::isfinite(o.view_center[k]) || std::fabs(o.view_center[k]) > 1e9)
      fail(DENER_ERR_INVALID_ARGUMENT,
           "opts->view_center[" + std::to_string(k) + "] must be finite and within 1e9 metres");
  check_flag(o.show_edges, "show_edges");
  check_flag(o.show_cr_circles, "show_cr_circles");
  check_flag(o.show_scale_bar, "show_scale_bar");
  check_flag(o.show_legend, "show_legend");
  check_flag(o.show_arena, "show_arena");
  check_flag(o.show_time, "show_time");
  check_flag(o.highlight_evader, "highlight_evader");
  range(o.line_thickness, 1, 64, "line_thickness");
  if (!std::isfinite(o.font_scale) || o.font_scale <= 0 || o.font_scale > 16)
    fail(DENER_ERR_INVALID_ARGUMENT, "opts->font_scale = " + std::to_string(o.font_scale) + " must be in (0, 16]");
  if (o.title) {
    const size_t n = strnlen(o.title, 1024);
    if (n >= 1024) fail(DENER_ERR_INVALID_ARGUMENT, "opts->title is longer than 1023 bytes");
    out.title.assign(o.title, n);
    for (char& ch : out.title)
      if (static_cast<unsigned char>(ch) < 32 || static_cast<unsigned char>(ch) > 126) ch = '?';
  }
  out.c.title = nullptr;  // never kept: the caller's string need not outlive the call
  return out;
}

// ----- reading a world -----------------------------------------------------------------------

SceneConfig read_scene_config(const dener_world* world) {
  require_not_null(world, "world");
  dener_world_config wc;
  std::memset(&wc, 0, sizeof wc);
  wc.struct_size = sizeof wc;
  check_dener(dener_world_config_get(world, &wc), "dener_world_config_get");
  dener_world_info info;
  std::memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  check_dener(dener_world_info_get(world, &info), "dener_world_info_get");
  SceneConfig c;
  c.n_pursuers = info.n_pursuers;
  c.n_evaders = info.n_evaders;
  c.n_obstacles = info.n_obstacles;
  c.pursuer_radius = wc.pursuer_radius;
  c.evader_radius = wc.evader_radius;
  c.obstacle_radius = wc.obstacle_radius;
  c.arena_half_size = wc.arena_half_size;
  c.dt = wc.dt;
  c.d_cr = wc.d_cr;
  c.protocol = wc.protocol;
  return c;
}

Frame read_frame(const dener_world* world, const SceneConfig& cfg, bool with_edges) {
  require_not_null(world, "world");
  dener_world_info info;
  std::memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  check_dener(dener_world_info_get(world, &info), "dener_world_info_get");
  if (info.n_pursuers != cfg.n_pursuers || info.n_evaders != cfg.n_evaders || info.n_obstacles != cfg.n_obstacles)
    fail(DENER_ERR_INVALID_ARGUMENT,
         "the world has " + std::to_string(info.n_pursuers) + " pursuers, " + std::to_string(info.n_evaders) +
             " evaders and " + std::to_string(info.n_obstacles) + " obstacles; the recorder was made for " +
             std::to_string(cfg.n_pursuers) + ", " + std::to_string(cfg.n_evaders) + " and " +
             std::to_string(cfg.n_obstacles));
  Frame f;
  const size_t n_agents = static_cast<size_t>(cfg.n_agents());
  f.agents.resize(n_agents * 2);
  f.obstacles.resize(static_cast<size_t>(cfg.n_obstacles) * 2);
  check_dener(dener_world_state_get(world, f.agents.data(), f.agents.size(), nullptr, 0,
                                    f.obstacles.empty() ? nullptr : f.obstacles.data(), f.obstacles.size()),
              "dener_world_state_get");
  f.steps = info.steps;
  f.episode = info.episode;
  if (with_edges && cfg.protocol != DENER_PROTOCOL_NONE) {
    f.offsets.resize(n_agents + 1);
    size_t n_edges = 0;
    check_dener(dener_world_neighbours_get(world, f.offsets.data(), f.offsets.size(), nullptr, 0, &n_edges),
                "dener_world_neighbours_get");
    f.indices.resize(n_edges);
    if (n_edges > 0)
      check_dener(dener_world_neighbours_get(world, f.offsets.data(), f.offsets.size(), f.indices.data(),
                                         f.indices.size(), nullptr),
                  "dener_world_neighbours_get");
    // Trust nothing across the boundary: a malformed CSR would index out of range.
    for (size_t i = 0; i < n_agents; ++i)
      if (f.offsets[i] < 0 || f.offsets[i] > f.offsets[i + 1] || static_cast<size_t>(f.offsets[i + 1]) > n_edges)
        fail(DENER_ERR_INTERNAL, "dener_world_neighbours_get returned inconsistent offsets");
    for (int32_t j : f.indices)
      if (j < 0 || static_cast<size_t>(j) >= n_agents)
        fail(DENER_ERR_INTERNAL, "dener_world_neighbours_get returned an agent index out of range");
  }
  return f;
}

}  // namespace dener::render
