#include "convert.hpp"

#include "guard.hpp"

namespace dener::capi {

dener_world_config to_c(const WorldConfig& c) {
  dener_world_config o{};
  o.struct_size = sizeof(o);
  o.n_pursuers = c.n_pursuers;
  o.n_evaders = c.n_evaders;
  o.n_obstacles = c.n_obstacles;
  o.arena_half_size = c.arena_half_size;
  o.pursuer_radius = c.pursuer_radius;
  o.pursuer_accel = c.pursuer_accel;
  o.pursuer_max_speed = c.pursuer_max_speed;
  o.evader_radius = c.evader_radius;
  o.evader_accel = c.evader_accel;
  o.evader_max_speed = c.evader_max_speed;
  o.obstacle_radius = c.obstacle_radius;
  o.dt = c.dt;
  o.damping = c.damping;
  o.mass = c.mass;
  o.contact_force = c.contact_force;
  o.contact_margin = c.contact_margin;
  o.episode_length = c.episode_length;
  o.obs_mode = static_cast<int32_t>(c.obs_mode);
  o.local_k_obstacles = c.local_k_obstacles;
  o.local_k_agents = c.local_k_agents;
  o.sensing_range = c.sensing_range;
  o.seed = c.seed;
  o.reward_mode = static_cast<int32_t>(c.reward_mode);
  o.protocol = static_cast<int32_t>(c.protocol);
  o.d_cr = c.d_cr;
  o.knn_k = c.knn_k;
  o.hops = c.hops;
  o.np_semantics = static_cast<int32_t>(c.np_semantics);
  for (int i = 0; i < 3; ++i) o.np_weights[i] = c.np_weights[static_cast<size_t>(i)];
  o.bound_form = static_cast<int32_t>(c.bound_form);
  o.bound_cap = c.bound_cap;
  o.w_collision = c.w_collision;
  o.w_capture = c.w_capture;
  o.capture_mode = static_cast<int32_t>(c.capture_mode);
  o.w_distance = c.w_distance;
  return o;
}

WorldConfig from_c(const dener_world_config* user) {
  const dener_world_config o = read_sized(user, kWorldConfigV1Size, to_c(WorldConfig{}), "world config");
  WorldConfig c;
  c.n_pursuers = o.n_pursuers;
  c.n_evaders = o.n_evaders;
  c.n_obstacles = o.n_obstacles;
  c.arena_half_size = o.arena_half_size;
  c.pursuer_radius = o.pursuer_radius;
  c.pursuer_accel = o.pursuer_accel;
  c.pursuer_max_speed = o.pursuer_max_speed;
  c.evader_radius = o.evader_radius;
  c.evader_accel = o.evader_accel;
  c.evader_max_speed = o.evader_max_speed;
  c.obstacle_radius = o.obstacle_radius;
  c.dt = o.dt;
  c.damping = o.damping;
  c.mass = o.mass;
  c.contact_force = o.contact_force;
  c.contact_margin = o.contact_margin;
  c.episode_length = o.episode_length;
  c.obs_mode = static_cast<ObsMode>(o.obs_mode);
  c.local_k_obstacles = o.local_k_obstacles;
  c.local_k_agents = o.local_k_agents;
  c.sensing_range = o.sensing_range;
  c.seed = o.seed;
  c.reward_mode = static_cast<RewardMode>(o.reward_mode);
  c.protocol = static_cast<Protocol>(o.protocol);
  c.d_cr = o.d_cr;
  c.knn_k = o.knn_k;
  c.hops = o.hops;
  c.np_semantics = static_cast<NpSemantics>(o.np_semantics);
  for (int i = 0; i < 3; ++i) c.np_weights[static_cast<size_t>(i)] = o.np_weights[i];
  c.bound_form = static_cast<BoundForm>(o.bound_form);
  c.bound_cap = o.bound_cap;
  c.w_collision = o.w_collision;
  c.w_capture = o.w_capture;
  c.capture_mode = static_cast<CaptureMode>(o.capture_mode);
  c.w_distance = o.w_distance;
  validate(c);
  return c;
}

}  // namespace dener::capi
