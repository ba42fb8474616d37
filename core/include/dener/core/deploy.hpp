// The deployment controller: the latest poses of real drones in, one position setpoint per
// pursuer out, each from that pursuer's own observation and its own exported actor, with the
// safety rules a flight needs (geofence, step limit, stale-pose hold/land, estop, ramps).
//
// How an action becomes a setpoint: the actor's u in [-1, 1]^2 is the MPE force command, so
// the setpoint is where the policy's world would put the pursuer after `horizon_steps` world
// steps of u from its measured position and velocity (the world's damping, accel, mass,
// max_speed and dt; contact forces left out: the setpoint is a free-flight prediction, and
// staying clear of obstacles is the policy's and the geofence's job). World units become
// metres through world_scale, then the point is clamped to the geofence and to max_step from
// the previous setpoint. z is not part of the policy: CHASE flies at `altitude`.
//
// Velocities are finite differences of a drone's two latest poses with distinct time stamps
// (no filter: a noisy pose source should be smoothed by the caller). The observation is the
// policy's world's own (World::observe_agent on the measured state), so in DENER_OBS_LOCAL a
// pursuer sees only what lies within its sensing range. With ObsMode::mpe the observation holds
// every agent: the controller accepts such policies, but they are not decentralised.
//
// Tracking: the poses say what the drones do, the setpoints only what they were told. A CHASE
// pursuer whose pose stays farther than max_tracking_error from its setpoint for longer than
// tracking_timeout_s, or a pursuer still on the ground (z <= fence_min[2] + landed_z) once the
// takeoff ramp's time plus tracking_timeout_s has passed, fails: HOLD that tick, then LAND,
// counted in tracking_failures. LAND becomes LANDED only when the ramp is down and a fresh pose
// says the drone is on the ground: with stale poses it stays LAND.
//
// tick() allocates nothing: every buffer is sized in the constructor.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "dener/core/learn/policy.hpp"
#include "dener/core/world.hpp"

namespace dener::core {

enum class DeployMode : int32_t { waiting = 0, takeoff = 1, chase = 2, hold = 3, land = 4, landed = 5, estop = 6 };
inline constexpr int32_t kDeployModes = 7;

// One row per field of dener_deploy_config (field.hpp). The fence defaults are for an arena
// half size of 1: default_deploy_config(L) fits them to the policy's arena. The rules between
// fields (fence_max > fence_min, altitude inside the fence, stale_land_s >= stale_hold_s,
// fence_min[2] + landed_z < altitude) are checked by validate(). The rows from max_pose_lead_s
// on were appended in 0.3 (a caller's older struct gives them their defaults).
// clang-format off
#define DENER_DEPLOY_FIELDS(X) \
  X(double, rate_hz, 20.0, 0, 1000, above, kNoNames, "ticks per second (stream at >= 10 Hz for a Crazyflie)") \
  X(double, altitude, 0.5, 0, 0, any, kNoNames, "CHASE flight z, metres (above fence_min[2], at most fence_max[2])") \
  X(double, world_scale, 1.0, 0, kInf, above, kNoNames, "metres per world unit") \
  X(Real3, fence_min, (Real3{-1.0, -1.0, 0.0}), 0, 0, any, kNoNames, "geofence corner, metres; fence_min[2] is the ground") \
  X(Real3, fence_max, (Real3{1.0, 1.0, 1.5}), 0, 0, any, kNoNames, "geofence corner, metres (each > fence_min)") \
  X(double, max_step, 0.1, 0, kInf, above, kNoNames, "largest setpoint change per tick (3-D), metres") \
  X(double, stale_hold_s, 0.3, 0, kInf, above, kNoNames, "pose older than this: HOLD") \
  X(double, stale_land_s, 1.5, 0, 0, any, kNoNames, "pose older than this: LAND (>= stale_hold_s)") \
  X(double, takeoff_speed, 0.3, 0, kInf, above, kNoNames, "m/s of the z ramp up") \
  X(double, land_speed, 0.3, 0, kInf, above, kNoNames, "m/s of the z ramp down") \
  X(double, pose_margin, 1.0, 0, kInf, closed, kNoNames, "poses farther outside the fence are rejected, metres") \
  X(int32_t, horizon_steps, 1, 1, 1000, closed, kNoNames, "world steps of the prediction") \
  X(double, max_pose_lead_s, 0.05, 0, kInf, closed, kNoNames, "a tick drops poses stamped later than its now + this, seconds (pose_set refuses those past the latest tick's now + stale_hold_s + this)") \
  X(double, max_pose_speed, 5.0, 0, kInf, above, kNoNames, "poses implying a faster move (3-D) from the drone's previous accepted pose are rejected, m/s") \
  X(double, max_tracking_error, 0.3, 0, kInf, above, kNoNames, "a CHASE pursuer farther (3-D) from its setpoint for longer than tracking_timeout_s holds, then lands, metres") \
  X(double, tracking_timeout_s, 1.0, 0, kInf, above, kNoNames, "tracking error allowed this long; also the slack after the takeoff ramp before a drone must be airborne, seconds") \
  X(double, landed_z, 0.1, 0, kInf, above, kNoNames, "a pose at most this above fence_min[2] is on the ground, metres (below altitude)")
// clang-format on

struct DeployConfig {
  DENER_DEPLOY_FIELDS(DENER_FIELD_MEMBER)
};

// The defaults for a policy whose world has arena half size `arena_half_size` (world units):
// the fence is the arena in x/y (scale 1) and [0, 1.5] m in z.
DeployConfig default_deploy_config(double arena_half_size);
// Throws Error(invalid_argument) naming the first offending field.
void validate(const DeployConfig& cfg);

struct DronePose {
  double t = 0.0;  // seconds, the same clock as tick()'s `now`
  double x = 0.0, y = 0.0, z = 0.0;
  double yaw = 0.0;
};

struct DeploySetpoint {
  int32_t drone = 0;
  DeployMode mode = DeployMode::waiting;
  double x = 0.0, y = 0.0, z = 0.0;
  double yaw = 0.0;
  double vx = 0.0, vy = 0.0;  // (this setpoint - the previous one) * rate_hz
};

struct DeployStatus {
  int64_t ticks = 0;
  int64_t poses_accepted = 0;
  int64_t poses_rejected = 0;
  bool estop = false;
  std::array<int32_t, kDeployModes> n_mode{};  // pursuers in each mode now
  // Setpoints that came out non-finite (a policy whose actions are NaN/Inf) and were replaced
  // by HOLD at the last finite setpoint: one per pursuer and tick.
  int64_t setpoints_rejected = 0;
  // Pursuers that did not follow their setpoints (tracking error above max_tracking_error for
  // longer than tracking_timeout_s, or still on the ground after the takeoff ramp plus
  // tracking_timeout_s): each went HOLD, then LAND. One per failure.
  int64_t tracking_failures = 0;
};

// The free-flight prediction of the mapping above, in world units: `steps` world steps of
// force accel * u from (p, v), each one World::integrate_agent (the world's own step).
Vec2 predict_position(const WorldConfig& world, bool evader, Vec2 p, Vec2 v, const double* u, int32_t steps);

class Deployment {
 public:
  // Borrows `policy`: it must outlive the controller. Throws on an invalid config.
  Deployment(learn::Policy& policy, const DeployConfig& cfg);

  const DeployConfig& config() const { return cfg_; }
  int32_t n_pursuers() const { return world_.n_pursuers(); }
  int32_t n_evaders() const { return world_.n_evaders(); }
  int32_t n_obstacles() const { return world_.n_obstacles(); }
  int32_t n_drones() const { return world_.n_agents(); }

  // Throws Error(invalid_argument) for a bad index, NaN/Inf, a pose outside the fence by more
  // than pose_margin, a time stamp older than the drone's previous pose or in the future (later
  // than the latest tick's now + stale_hold_s + max_pose_lead_s; the next tick drops one later
  // than its own now + max_pose_lead_s, counted too), or a move from the drone's
  // previous accepted pose faster than max_pose_speed over the time between the two stamps
  // (whatever that gap: a pose after a long gap may lie farther away, but never farther than the
  // drone could have flown); a rejected pose is counted and changes nothing else.
  void set_pose(int32_t drone, const DronePose& pose);
  // xy: 2 * n_obstacles metres, finite. Until the first call the obstacles are invisible.
  void set_obstacles(const double* xy, size_t n);

  // Arms every WAITING pursuer and every LANDED one whose pose is fresh at the latest tick's
  // now (a LANDED drone without a fresh pose is not armed: call again once it is back); each
  // takes off at the first tick with a fresh pose. Error(state) while the emergency stop is
  // engaged.
  void takeoff();
  void land();
  // Release: a pursuer whose fresh pose says it is down is LANDED; one that is airborne, or
  // whose pose is stale, is LAND (ramping from its pose if fresh, else with the setpoint on the
  // ground at its last x, y) until a fresh pose says it is down; one without a pose WAITING.
  void estop(bool engaged);

  // One setpoint per pursuer into out[0 .. n_pursuers). `now` must be finite and not earlier
  // than the previous tick's. Allocates nothing.
  void tick(double now, DeploySetpoint* out, size_t n_out);

  DeployStatus status() const;
  DeployMode mode(int32_t pursuer) const { return drones_[static_cast<size_t>(pursuer)].mode; }

  // n_pursuers setpoints owned by the controller, for callers (the C ABI) that tick into it and
  // convert, so that their tick does not allocate either.
  DeploySetpoint* scratch() { return scratch_.data(); }
  size_t scratch_size() const { return scratch_.size(); }

 private:
  struct Drone {
    bool has_pose = false;
    DronePose pose;          // the latest accepted pose
    Vec2 vel{};              // m/s, finite difference of the two latest distinct poses
    DeployMode mode = DeployMode::waiting;
    bool takeoff_pending = false;  // takeoff() asked for it; consumed when TAKEOFF starts
    bool has_setpoint = false;
    double sx = 0.0, sy = 0.0, sz = 0.0;  // the last setpoint sent (pursuers)
    // Tracking (pursuers): the time by which a drone that took off must be airborne (the ramp's
    // time plus tracking_timeout_s), since when its tracking error has been above the bound
    // (NaN: not above), and whether it failed (HOLD this tick, LAND from the next).
    double airborne_by = 0.0;
    double off_track_since = std::numeric_limits<double>::quiet_NaN();
    bool tracking_failed = false;
    // The pose the latest tick used, for drop_future_poses.
    bool tick_has_pose = false;
    DronePose tick_pose;
    Vec2 tick_vel{};
  };

  void begin_land(Drone& d);
  void release_estop(Drone& d);
  // Moves the setpoint towards (x, y, z) within the fence and max_step; returns false and
  // leaves it where it was (counted in setpoints_rejected) if the target is not finite.
  bool step_limited(Drone& d, double x, double y, double z, DeploySetpoint& out);
  void load_world();

  // tick(), in its order: the arguments checked before anything changes, then per pursuer its
  // mode (a pending takeoff starts on a fresh pose; a stale pose holds, then lands), its
  // setpoint moved by that mode, and the position the setpoint reports.
  void check_tick(double now, const DeploySetpoint* out, size_t n_out) const;
  void tick_pursuer(int32_t i, double now, DeploySetpoint& sp);
  void start_takeoff_when_due(Drone& d, bool fresh, double now);
  void follow_pose_age(Drone& d, double age);
  // A fresh pose against the last setpoint: a CHASE pursuer off its setpoint for too long, or a
  // TAKEOFF/CHASE pursuer still on the ground past airborne_by, fails: HOLD now, LAND next tick.
  void check_tracking(Drone& d, double now);
  bool pose_down(const Drone& d) const { return d.pose.z <= cfg_.fence_min[2] + cfg_.landed_z; }
  bool fresh(const Drone& d, double now) const { return d.has_pose && now - d.pose.t <= cfg_.stale_hold_s; }
  // Every tick drops (counts in poses_rejected) a pose stamped later than its now +
  // max_pose_lead_s, going back to the pose the previous tick used (none before the first
  // tick: set_pose has no clock then), and keeps the poses it uses for the next one.
  void drop_future_poses(double now);
  // Returns the mode the setpoint reports: the one it was moved in (TAKEOFF and LAND report
  // themselves on the tick that ends them).
  DeployMode move_setpoint(int32_t i, Drone& d, DeploySetpoint& sp, double now);
  void report_position(const Drone& d, DeploySetpoint& sp) const;

  learn::Policy& policy_;
  DeployConfig cfg_;
  World world_;              // the policy's world, used for its observation only
  std::vector<Drone> drones_;
  std::vector<Vec2> pos_, vel_, obstacles_;  // world units, rebuilt every tick
  std::vector<double> obs_;
  std::vector<DeploySetpoint> scratch_;
  DeployStatus status_;
  bool have_tick_ = false;
  double last_now_ = 0.0;
};

}  // namespace dener::core
