// The world's configuration: simple_tag's physics, the observation, the network and Table I.
// DENER_WORLD_FIELDS is the one description of every field (see field.hpp for its columns):
// WorldConfig, its defaults and validation, the JSON of policy files, the C struct
// dener_world_config (checked against it at compile time) and the C ABI's reflection all come
// from it. The fields' meaning is documented at dener_world_config in dener.h.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "dener/core/field.hpp"

namespace dener::core {

enum class ObsMode : int32_t { mpe = 0, local = 1 };
enum class RewardMode : int32_t { mpe = 0, dener = 1 };
enum class Protocol : int32_t { none = 0, cr = 1, knn = 2 };
enum class NpSemantics : int32_t { walks = 0, shortest = 1 };
enum class BoundForm : int32_t { exp = 0, mpe_scaled = 1 };
enum class CaptureMode : int32_t { shared = 0, individual = 1 };
enum class Integration : int32_t { openai = 0, mpe2 = 1 };

// The enums' names by value, as config files write them.
inline constexpr const char* kObsModeNames[] = {"mpe", "local"};
inline constexpr const char* kRewardModeNames[] = {"mpe", "dener"};
inline constexpr const char* kProtocolNames[] = {"none", "cr", "knn"};
inline constexpr const char* kNpSemanticsNames[] = {"walks", "shortest"};
inline constexpr const char* kBoundFormNames[] = {"exp", "mpe_scaled"};
inline constexpr const char* kCaptureModeNames[] = {"shared", "individual"};
inline constexpr const char* kIntegrationNames[] = {"openai", "mpe2"};

inline constexpr int32_t kMaxAgents = 10000;   // per team
inline constexpr int32_t kMaxObstacles = 10000;
inline constexpr int32_t kMaxLocalK = 64;       // local_k_obstacles / local_k_agents

// Bounds of the physics. Within them nothing a step computes from a finite state and actions
// |u| <= 1e280 can overflow (issue 12: pursuer_accel = 1e308 or mass = 1e-310 made positions
// Inf/NaN): the velocity change per step is at most |u| kMaxAccel / kMinMass * kMaxDt plus the
// contact forces, below kMaxContactForce * (2 kMaxLength + kMaxLength) per pair over mass,
// and a position moves at most kMaxSpeed * kMaxDt per step. They are far outside any
// drone-sized or MPE-sized world (MPE: accel 3-4, mass 1, dt 0.1, speeds ~1, arenas ~1-50 m).
inline constexpr double kMaxLength = 1e6;          // metres: arena_half_size and the radii
inline constexpr double kMaxAccel = 1e6;           // pursuer_accel, evader_accel
inline constexpr double kMaxSpeed = 1e6;           // m/s: the max speeds
inline constexpr double kMaxDt = 1e3;              // seconds per step
inline constexpr double kMinMass = 1e-6;           // mass: below it force / mass is a blow-up
inline constexpr double kMaxMass = 1e6;
inline constexpr double kMaxContactForce = 1e9;    // contact_force (stiffness)
inline constexpr double kMinContactMargin = 1e-9;  // contact_margin: gap / margin stays finite
// Actions: MPE does not clip u and the actors give [-1, 1]; beyond 1e6 an action is a bug, and
// with it bounded no step from a state within kMaxState can overflow (World::step).
inline constexpr double kMaxAction = 1e6;
// An injected state (World::set_state: a caller's, a checkpoint's): |position| and |velocity|
// per axis at most this, so a squared distance, (2e150)^2 * 2, stays finite. Steps cannot leave
// it: a position moves at most kMaxSpeed * kMaxDt = 1e9 per step. (Under integration = mpe2 the
// first step after an injection moves a position by the injected, not yet clamped, velocity
// times dt, up to kMaxState * kMaxDt = 1e153; (2e153)^2 * 2 is still finite.)
inline constexpr double kMaxState = 1e150;
// Whether every v[i] is finite with |v[i]| <= bound (NaN fails the comparison): the fast check
// in front of the per-element one that names the first bad value. Branch-free, so the compiler
// vectorises it (a 256-world vecenv step checks 2,048 actions or more on the caller's thread).
inline bool all_within(const double* v, size_t n, double bound) {
  unsigned bad = 0;  // an unsigned |=, not a bool &=: GCC 12 vectorises only the former
  for (size_t i = 0; i < n; ++i) bad |= !(std::abs(v[i]) <= bound);
  return bad == 0;
}
// Reward weights (w_*, np_weights, bound_cap): each term is a weight times a count (< 1e13
// walks), a distance (< 1e151) or a capped bound, so with |weight| <= 1e6 every reward is finite.
inline constexpr double kMaxRewardWeight = 1e6;

// clang-format off
#define DENER_WORLD_FIELDS(X) \
  X(int32_t, n_pursuers, 3, 1, kMaxAgents, closed, kNoNames, "pursuers (agents 0 .. n_pursuers-1); simple_tag has 3") \
  X(int32_t, n_evaders, 1, 1, kMaxAgents, closed, kNoNames, "evaders (agents after the pursuers)") \
  X(int32_t, n_obstacles, 2, 0, kMaxObstacles, closed, kNoNames, "immovable discs") \
  X(double, arena_half_size, 1.0, 0, kMaxLength, above, kNoNames, "L in metres: reset draws agents in [-L, L]^2, obstacles in [-0.9L, 0.9L]^2") \
  X(double, pursuer_radius, 0.075, 0, kMaxLength, above, kNoNames, "metres") \
  X(double, pursuer_accel, 3.0, 0, kMaxAccel, closed, kNoNames, "force = accel * u") \
  X(double, pursuer_max_speed, 1.0, 0, kMaxSpeed, above, kNoNames, "m/s") \
  X(double, evader_radius, 0.05, 0, kMaxLength, above, kNoNames, "metres") \
  X(double, evader_accel, 4.0, 0, kMaxAccel, closed, kNoNames, "force = accel * u") \
  X(double, evader_max_speed, 1.3, 0, kMaxSpeed, above, kNoNames, "m/s: 30% faster than a pursuer, as in the paper") \
  X(double, obstacle_radius, 0.2, 0, kMaxLength, above, kNoNames, "metres") \
  X(double, dt, 0.1, 0, kMaxDt, above, kNoNames, "seconds per step") \
  X(double, damping, 0.25, 0, 1, closed, kNoNames, "velocity damping per step") \
  X(double, mass, 1.0, kMinMass, kMaxMass, closed, kNoNames, "of every agent") \
  X(double, contact_force, 100.0, 0, kMaxContactForce, closed, kNoNames, "stiffness of the contact force") \
  X(double, contact_margin, 1e-3, kMinContactMargin, kMaxLength, closed, kNoNames, "softness k of the contact force k*softplus(-gap/k)") \
  X(int32_t, episode_length, 25, 1, 100000000, closed, kNoNames, "steps per episode (scale it with L, about 25 L)") \
  X(ObsMode, obs_mode, ObsMode::mpe, 0, 0, closed, kObsModeNames, "mpe: simple_tag's layout; local: fixed size, within sensing range") \
  X(int32_t, local_k_obstacles, 3, 0, kMaxLocalK, closed, kNoNames, "local observation: nearest obstacles seen") \
  X(int32_t, local_k_agents, 2, 0, kMaxLocalK, closed, kNoNames, "local observation: nearest agents of the other role set seen") \
  X(double, sensing_range, 1.0, 0, kInf, above, kNoNames, "local observation: sensing radius, metres") \
  X(uint64_t, seed, 0, 0, 0, any, kNoNames, "seed of the reset stream") \
  X(RewardMode, reward_mode, RewardMode::dener, 0, 0, closed, kRewardModeNames, "mpe: simple_tag's reward; dener: Table I plus eq. 1") \
  X(Protocol, protocol, Protocol::knn, 0, 0, closed, kProtocolNames, "the network: none, coverage range or k nearest neighbours") \
  X(double, d_cr, 1.0, 0, kInf, above, kNoNames, "CR range, metres") \
  X(int32_t, knn_k, 2, 1, 2 * kMaxAgents, closed, kNoNames, "kNN: neighbours per agent (>= the other agents: all of them)") \
  X(int32_t, hops, 3, 1, 3, closed, kNoNames, "terms of eq. 1 used") \
  X(NpSemantics, np_semantics, NpSemantics::walks, 0, 0, closed, kNpSemanticsNames, "walks: eq. 1 literally; shortest: c_h of the fewest hops") \
  X(Real3, np_weights, (Real3{1.0, 0.7, 0.4}), -kMaxRewardWeight, kMaxRewardWeight, closed, kNoNames, "c1, c2, c3 of eq. 1") \
  X(BoundForm, bound_form, BoundForm::exp, 0, 0, closed, kBoundFormNames, "exp: min(exp(5(|x| - L)), cap); mpe_scaled: bound(|x| / L)") \
  X(double, bound_cap, 10.0, 0, kMaxRewardWeight, closed, kNoNames, "per-axis cap of the exp bound") \
  X(double, w_collision, 1.0, -kMaxRewardWeight, kMaxRewardWeight, closed, kNoNames, "C = -w_collision per overlapping teammate or obstacle") \
  X(double, w_capture, 10.0, -kMaxRewardWeight, kMaxRewardWeight, closed, kNoNames, "CR per pursuer-evader contact") \
  X(CaptureMode, capture_mode, CaptureMode::shared, 0, 0, closed, kCaptureModeNames, "shared: the team's contacts; individual: one's own") \
  X(double, w_distance, 0.1, -kMaxRewardWeight, kMaxRewardWeight, closed, kNoNames, "DR_P = w_distance * distance to the nearest evader") \
  X(Integration, integration, Integration::openai, 0, 0, closed, kIntegrationNames, "openai: velocity, then position (openai/multiagent-particle-envs); mpe2: position with the old velocity first (MPE2, PettingZoo's mpe)")
// clang-format on

struct WorldConfig {
  DENER_WORLD_FIELDS(DENER_FIELD_MEMBER)

  int32_t n_agents() const { return n_pursuers + n_evaders; }
};

// Throws dener::Error(invalid_argument) naming the first offending field.
void validate(const WorldConfig& cfg);

}  // namespace dener::core
