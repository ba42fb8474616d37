// The C ABI of dener::core::World: validation at the boundary, then a call into core.
#include <algorithm>
#include <memory>

#include "convert.hpp"
#include "dener/core/learn/trainer.hpp"
#include "dener/core/world.hpp"
#include "guard.hpp"
#include "handles.hpp"

using dener::capi::guard;
using dener::capi::require_capacity;
using dener::capi::require_not_null;

namespace {

const dener::core::World& world_of(const dener_world* w) {
  require_not_null(w, "world");
  return w->get();
}
dener::core::World& world_of(dener_world* w) {
  require_not_null(w, "world");
  return w->get();
}

size_t agent_values(const dener::core::World& w) { return static_cast<size_t>(w.n_agents()) * 2; }

void fill_info(const dener::core::World& w, dener_world_info& info) {
  info.n_agents = w.n_agents();
  info.n_pursuers = w.n_pursuers();
  info.n_evaders = w.n_evaders();
  info.n_obstacles = w.n_obstacles();
  info.action_dim = 2;
  info.obs_stride = w.obs_stride();
  info.obs_dim_pursuer = w.obs_dim(0);
  info.obs_dim_evader = w.obs_dim(w.n_pursuers());
  info.n_reward_terms = DENER_TERM_COUNT;
  info.episode_length = w.config().episode_length;
  info.steps = w.steps();
  info.episode = w.episode();
  info.rng_state = w.rng_state();
}

}  // namespace

namespace dener::capi {
void world_info(const dener::core::World& w, dener_world_info* info) {
  const size_t size = output_size(info, kWorldInfoV1Size, "info");
  dener_world_info out{};
  fill_info(w, out);
  write_sized(info, out, size);
}
}  // namespace dener::capi

extern "C" {

DENER_API dener_status dener_world_config_default(dener_world_config* cfg, size_t struct_size) {
  return guard(__func__, [&] {
    dener::capi::write_default(cfg, struct_size, dener::capi::kWorldConfigV1Size,
                               dener::capi::to_c(dener::core::WorldConfig{}));
  });
}

DENER_API dener_status dener_world_config_validate(const dener_world_config* cfg) {
  return guard(__func__, [&] { (void)dener::capi::from_c(cfg); });
}

DENER_API dener_status dener_world_create(const dener_world_config* cfg, dener_world** out) {
  if (out) *out = nullptr;
  return guard(__func__, [&] {
    require_not_null(out, "out");
    const dener::core::WorldConfig c = dener::capi::from_c(cfg);
    *out = new dener_world(std::make_unique<dener::core::World>(c));
  });
}

DENER_API void dener_world_destroy(dener_world* world) {
  if (world && !world->is_borrowed) delete world;
}

DENER_API dener_status dener_world_config_get(const dener_world* world, dener_world_config* cfg) {
  return guard(__func__, [&] {
    const dener::core::World& w = world_of(world);
    const size_t size = dener::capi::output_size(cfg, dener::capi::kWorldConfigV1Size, "cfg");
    dener::capi::write_sized(cfg, dener::capi::to_c(w.config()), size);
  });
}

DENER_API dener_status dener_world_info_get(const dener_world* world, dener_world_info* info) {
  return guard(__func__, [&] { dener::capi::world_info(world_of(world), info); });
}

DENER_API dener_status dener_world_reset(dener_world* world) {
  return guard(__func__, [&] { world_of(world).reset(); });
}

DENER_API dener_status dener_world_reset_seeded(dener_world* world, uint64_t seed) {
  return guard(__func__, [&] { world_of(world).reset_seeded(seed); });
}

DENER_API dener_status dener_world_step(dener_world* world, const double* actions, size_t n_actions) {
  return guard(__func__, [&] {
    dener::core::World& w = world_of(world);
    require_not_null(actions, "actions");
    require_capacity(n_actions, agent_values(w), "actions");
    w.step(actions);
  });
}

DENER_API dener_status dener_world_observe(const dener_world* world, double* obs, size_t n_obs) {
  return guard(__func__, [&] {
    const dener::core::World& w = world_of(world);
    require_not_null(obs, "obs");
    require_capacity(n_obs, static_cast<size_t>(w.n_agents()) * w.obs_stride(), "obs");
    w.observe(obs, w.obs_stride());
  });
}

DENER_API dener_status dener_world_obs_dim_get(const dener_world* world, int32_t agent, int32_t* dim) {
  return guard(__func__, [&] {
    const dener::core::World& w = world_of(world);
    require_not_null(dim, "dim");
    if (agent < 0 || agent >= w.n_agents())
      dener::core::invalid("agent = " + std::to_string(agent) + " is outside [0, " + std::to_string(w.n_agents()) + ")");
    *dim = w.obs_dim(agent);
  });
}

DENER_API dener_status dener_world_rewards_get(const dener_world* world, double* rewards, size_t n_rewards) {
  return guard(__func__, [&] {
    const dener::core::World& w = world_of(world);
    require_not_null(rewards, "rewards");
    require_capacity(n_rewards, w.rewards().size(), "rewards");
    std::copy(w.rewards().begin(), w.rewards().end(), rewards);
  });
}

DENER_API dener_status dener_world_reward_terms_get(const dener_world* world, double* terms, size_t n_terms) {
  return guard(__func__, [&] {
    const dener::core::World& w = world_of(world);
    require_not_null(terms, "terms");
    require_capacity(n_terms, w.terms().size(), "terms");
    std::copy(w.terms().begin(), w.terms().end(), terms);
  });
}

DENER_API dener_status dener_world_state_get(const dener_world* world, double* agent_pos, size_t n_agent_pos,
                                             double* agent_vel, size_t n_agent_vel, double* obstacle_pos,
                                             size_t n_obstacle_pos) {
  return guard(__func__, [&] {
    const dener::core::World& w = world_of(world);
    const size_t na = agent_values(w), no = static_cast<size_t>(w.n_obstacles()) * 2;
    if (agent_pos) require_capacity(n_agent_pos, na, "agent_pos");
    if (agent_vel) require_capacity(n_agent_vel, na, "agent_vel");
    if (obstacle_pos) require_capacity(n_obstacle_pos, no, "obstacle_pos");
    if (agent_pos) std::copy_n(&w.positions().data()->x, na, agent_pos);
    if (agent_vel) std::copy_n(&w.velocities().data()->x, na, agent_vel);
    if (obstacle_pos && no > 0) std::copy_n(&w.obstacles().data()->x, no, obstacle_pos);
  });
}

DENER_API dener_status dener_world_state_set(dener_world* world, const double* agent_pos, size_t n_agent_pos,
                                             const double* agent_vel, size_t n_agent_vel,
                                             const double* obstacle_pos, size_t n_obstacle_pos) {
  return guard(__func__, [&] {
    dener::core::World& w = world_of(world);
    const size_t na = agent_values(w), no = static_cast<size_t>(w.n_obstacles()) * 2;
    if (agent_pos) require_capacity(n_agent_pos, na, "agent_pos");
    if (agent_vel) require_capacity(n_agent_vel, na, "agent_vel");
    if (obstacle_pos) require_capacity(n_obstacle_pos, no, "obstacle_pos");
    static_assert(sizeof(dener::core::Vec2) == 2 * sizeof(double), "Vec2 must be two packed doubles");
    w.set_state(reinterpret_cast<const dener::core::Vec2*>(agent_pos), reinterpret_cast<const dener::core::Vec2*>(agent_vel),
                reinterpret_cast<const dener::core::Vec2*>(obstacle_pos));
  });
}

DENER_API dener_status dener_world_counters_set(dener_world* world, int64_t steps, int64_t episode,
                                                uint64_t rng_state) {
  return guard(__func__, [&] {
    dener::core::World& w = world_of(world);
    using dener::core::World;
    if (steps < 0 || steps > World::kMaxCounter)
      dener::core::invalid("steps = " + std::to_string(steps) + " is outside 0 .. 2^53");
    if (episode < 0 || episode > World::kMaxCounter)
      dener::core::invalid("episode = " + std::to_string(episode) + " is outside 0 .. 2^53");
    w.restore_counters(steps, episode, rng_state);
  });
}

DENER_API dener_status dener_world_neighbours_get(const dener_world* world, int32_t* offsets, size_t n_offsets,
                                              int32_t* indices, size_t n_indices, size_t* n_edges) {
  return guard(__func__, [&] {
    const dener::core::World& w = world_of(world);
    const dener::core::Network& net = w.network();
    if (!offsets && !indices && !n_edges)
      dener::core::fail(dener::core::Errc::null_pointer, "offsets, indices and n_edges are all NULL");
    if (offsets) require_capacity(n_offsets, net.offsets.size(), "offsets");
    if (indices) require_capacity(n_indices, net.indices.size(), "indices");
    if (n_edges) *n_edges = net.indices.size();
    if (offsets) std::copy(net.offsets.begin(), net.offsets.end(), offsets);
    if (indices) std::copy(net.indices.begin(), net.indices.end(), indices);
  });
}

DENER_API dener_status dener_world_network_stats_get(const dener_world* world, dener_network_stats* stats) {
  return guard(__func__, [&] {
    const dener::core::World& w = world_of(world);
    const size_t size = dener::capi::output_size(stats, dener::capi::kNetworkStatsV1Size, "stats");
    const dener::core::NetworkStats s = w.network_stats();
    dener_network_stats out{};
    out.n_edges = s.n_edges;
    out.mean_degree = s.mean_degree;
    out.reach_share = s.reach_share;
    out.mean_r_np = s.mean_r_np;
    dener::capi::write_sized(stats, out, size);
  });
}

DENER_API dener_status dener_world_metrics_get(const dener_world* world, dener_step_metrics* metrics) {
  return guard(__func__, [&] {
    const dener::core::World& w = world_of(world);
    const size_t size = dener::capi::output_size(metrics, sizeof(dener_step_metrics), "metrics");
    const dener::core::learn::StepStats s = dener::core::learn::step_stats(w);
    dener_step_metrics out{};
    out.dist_min = s.dist_min;
    out.dist_mean = s.dist_mean;
    out.dist_max = s.dist_max;
    out.captures = s.captures;
    dener::capi::write_sized(metrics, out, size);
  });
}

}  // extern "C"
