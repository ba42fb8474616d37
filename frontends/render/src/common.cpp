// Reading a world through the C ABI (the options are options.cpp's).
#include <cstring>
#include <string>

#include "internal.hpp"

namespace dener::render {

void check_dener(dener_status status, const char* call) {
  if (status != DENER_OK) fail(status, std::string(call) + " failed: " + dener_last_error());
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
