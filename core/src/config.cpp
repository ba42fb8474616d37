#include "dener/core/config.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "dener/core/error.hpp"

namespace dener::core {
namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void require_int(const char* field, int64_t v, int64_t lo, int64_t hi) {
  if (v < lo || v > hi)
    invalid(std::string("world config: ") + field + " = " + std::to_string(v) + " is outside [" +
            std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

void require_finite(const char* field, double v) {
  if (!std::isfinite(v)) invalid(std::string("world config: ") + field + " = " + num(v) + " is not finite");
}

void require_positive(const char* field, double v) {
  require_finite(field, v);
  if (!(v > 0.0)) invalid(std::string("world config: ") + field + " = " + num(v) + " must be > 0");
}

void require_nonnegative(const char* field, double v) {
  require_finite(field, v);
  if (!(v >= 0.0)) invalid(std::string("world config: ") + field + " = " + num(v) + " must be >= 0");
}

}  // namespace

void validate(const WorldConfig& c) {
  require_int("n_pursuers", c.n_pursuers, 1, kMaxAgents);
  require_int("n_evaders", c.n_evaders, 1, kMaxAgents);
  require_int("n_obstacles", c.n_obstacles, 0, kMaxObstacles);
  require_positive("arena_half_size", c.arena_half_size);
  require_positive("pursuer_radius", c.pursuer_radius);
  require_nonnegative("pursuer_accel", c.pursuer_accel);
  require_positive("pursuer_max_speed", c.pursuer_max_speed);
  require_positive("evader_radius", c.evader_radius);
  require_nonnegative("evader_accel", c.evader_accel);
  require_positive("evader_max_speed", c.evader_max_speed);
  require_positive("obstacle_radius", c.obstacle_radius);
  require_positive("dt", c.dt);
  require_nonnegative("damping", c.damping);
  if (c.damping > 1.0) invalid("world config: damping = " + num(c.damping) + " must be <= 1");
  require_positive("mass", c.mass);
  require_nonnegative("contact_force", c.contact_force);
  require_positive("contact_margin", c.contact_margin);
  require_int("episode_length", c.episode_length, 1, 100000000);
  require_int("obs_mode", static_cast<int32_t>(c.obs_mode), 0, 1);
  require_int("local_k_obstacles", c.local_k_obstacles, 0, kMaxLocalK);
  require_int("local_k_agents", c.local_k_agents, 0, kMaxLocalK);
  require_positive("sensing_range", c.sensing_range);
  require_int("reward_mode", static_cast<int32_t>(c.reward_mode), 0, 1);
  require_int("protocol", static_cast<int32_t>(c.protocol), 0, 2);
  require_positive("d_cr", c.d_cr);
  require_int("knn_k", c.knn_k, 1, 2 * kMaxAgents);
  require_int("hops", c.hops, 1, 3);
  require_int("np_semantics", static_cast<int32_t>(c.np_semantics), 0, 1);
  require_finite("np_weights[0]", c.np_weights[0]);
  require_finite("np_weights[1]", c.np_weights[1]);
  require_finite("np_weights[2]", c.np_weights[2]);
  require_int("bound_form", static_cast<int32_t>(c.bound_form), 0, 1);
  require_nonnegative("bound_cap", c.bound_cap);
  require_finite("w_collision", c.w_collision);
  require_finite("w_capture", c.w_capture);
  require_int("capture_mode", static_cast<int32_t>(c.capture_mode), 0, 1);
  require_finite("w_distance", c.w_distance);
}

}  // namespace dener::core
