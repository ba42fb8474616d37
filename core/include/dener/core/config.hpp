// The world's configuration: simple_tag's physics, the observation, the network and Table I.
// Defaults are the ones documented in capi/include/dener/dener.h (dener_world_config).
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace dener::core {

enum class ObsMode : int32_t { mpe = 0, local = 1 };
enum class RewardMode : int32_t { mpe = 0, dener = 1 };
enum class Protocol : int32_t { none = 0, cr = 1, knn = 2 };
enum class NpSemantics : int32_t { walks = 0, shortest = 1 };
enum class BoundForm : int32_t { exp = 0, mpe_scaled = 1 };
enum class CaptureMode : int32_t { shared = 0, individual = 1 };

inline constexpr int32_t kMaxAgents = 10000;   // per team
inline constexpr int32_t kMaxObstacles = 10000;
inline constexpr int32_t kMaxLocalK = 64;       // local_k_obstacles / local_k_agents

struct WorldConfig {
  int32_t n_pursuers = 3;
  int32_t n_evaders = 1;
  int32_t n_obstacles = 2;
  double arena_half_size = 1.0;

  double pursuer_radius = 0.075;
  double pursuer_accel = 3.0;
  double pursuer_max_speed = 1.0;
  double evader_radius = 0.05;
  double evader_accel = 4.0;
  double evader_max_speed = 1.3;
  double obstacle_radius = 0.2;

  double dt = 0.1;
  double damping = 0.25;
  double mass = 1.0;
  double contact_force = 100.0;
  double contact_margin = 1e-3;

  int32_t episode_length = 25;

  ObsMode obs_mode = ObsMode::mpe;
  int32_t local_k_obstacles = 3;
  int32_t local_k_agents = 2;
  double sensing_range = 1.0;

  uint64_t seed = 0;

  RewardMode reward_mode = RewardMode::dener;

  Protocol protocol = Protocol::knn;
  double d_cr = 1.0;
  int32_t knn_k = 2;
  int32_t hops = 3;
  NpSemantics np_semantics = NpSemantics::walks;
  std::array<double, 3> np_weights = {1.0, 0.7, 0.4};

  BoundForm bound_form = BoundForm::exp;
  double bound_cap = 10.0;
  double w_collision = 1.0;
  double w_capture = 10.0;
  CaptureMode capture_mode = CaptureMode::shared;
  double w_distance = 0.1;

  int32_t n_agents() const { return n_pursuers + n_evaders; }
};

// Throws dener::Error(invalid_argument) naming the first offending field.
void validate(const WorldConfig& cfg);

}  // namespace dener::core
