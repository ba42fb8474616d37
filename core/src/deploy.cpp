#include "dener/core/deploy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "dener/core/error.hpp"

namespace dener::core {
namespace {

// Drones without a pose and obstacles not yet given sit this far away (world units), spaced
// apart: outside every sensing range, so a local observation shows them as invisible.
constexpr double kFar = 1e6;
// Two poses closer in time than this give no velocity (the difference would be noise or Inf).
constexpr double kMinPoseDt = 1e-6;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void require(bool ok, const std::string& field, double value, const char* rule) {
  if (!ok) invalid("deploy config: " + field + " = " + num(value) + " " + rule);
}

// The 3-D distance between (ax, ay, az) and (bx, by, bz), metres.
double distance3(double ax, double ay, double az, double bx, double by, double bz) {
  const double dx = ax - bx, dy = ay - by, dz = az - bz;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

bool finite_all(const DronePose& p) {
  return std::isfinite(p.t) && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
         std::isfinite(p.yaw);
}

}  // namespace

DeployConfig default_deploy_config(double arena_half_size) {
  DeployConfig c;
  c.fence_min = {-arena_half_size * c.world_scale, -arena_half_size * c.world_scale, 0.0};
  c.fence_max = {arena_half_size * c.world_scale, arena_half_size * c.world_scale, 1.5};
  return c;
}

void validate(const DeployConfig& c) {
  static constexpr const char* kWhat = "deploy config";
  DENER_DEPLOY_FIELDS(DENER_FIELD_CHECK)
  // Rules between fields.
  static const char* axis[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const std::string i = "[" + std::to_string(k) + "]";
    require(c.fence_max[k] > c.fence_min[k], "fence_max" + i, c.fence_max[k],
            (std::string("must be > fence_min") + i + " (" + axis[k] + ")").c_str());
  }
  require(c.altitude > c.fence_min[2] && c.altitude <= c.fence_max[2], "altitude", c.altitude,
          "must lie above fence_min[2] (the ground) and at most fence_max[2]");
  require(c.stale_land_s >= c.stale_hold_s, "stale_land_s", c.stale_land_s, "must be finite and >= stale_hold_s");
  require(c.fence_min[2] + c.landed_z < c.altitude, "landed_z", c.landed_z,
          "must be below altitude - fence_min[2] (a drone at the altitude would count as on the ground)");
}

Vec2 predict_position(const WorldConfig& w, bool evader, Vec2 p, Vec2 v, const double* u, int32_t steps) {
  const double accel = evader ? w.evader_accel : w.pursuer_accel;
  // The force World::step gives an action u when no contact acts, integrated by the world's
  // own step, so one step matches a World step bit for bit.
  const Vec2 f{u[0] * accel, u[1] * accel};
  for (int32_t s = 0; s < steps; ++s) World::integrate_agent(w, evader, f, p, v);
  return p;
}

Deployment::Deployment(learn::Policy& policy, const DeployConfig& cfg)
    : policy_(policy), cfg_(cfg), world_(policy.world_config()) {
  validate(cfg_);
  const int32_t na = world_.n_agents();
  if (policy_.n_agents() != na)
    fail(Errc::format, "policy has " + std::to_string(policy_.n_agents()) + " actors but its world has " +
                           std::to_string(na) + " agents");
  for (int32_t i = 0; i < world_.n_pursuers(); ++i)
    if (policy_.obs_dim(i) != world_.obs_dim(i))
      fail(Errc::format, "policy actor " + std::to_string(i) + " takes " + std::to_string(policy_.obs_dim(i)) +
                             " inputs but its world's observation has " + std::to_string(world_.obs_dim(i)));
  // All-pairs loops for the observations: no grid to regrow as the drones spread out, so tick()
  // never allocates; results are the same as the grid's.
  world_.set_brute_force_limit(std::numeric_limits<int32_t>::max());
  drones_.resize(static_cast<size_t>(na));
  pos_.resize(static_cast<size_t>(na));
  vel_.resize(static_cast<size_t>(na));
  obstacles_.resize(static_cast<size_t>(world_.n_obstacles()));
  obs_.assign(static_cast<size_t>(world_.obs_stride()), 0.0);
  scratch_.resize(static_cast<size_t>(world_.n_pursuers()));

  // Warm-up: everything at one point, so every agent and obstacle is a candidate of every local
  // observation and the world's scratch reaches its largest size now, not during a tick.
  std::fill(pos_.begin(), pos_.end(), Vec2{});
  std::fill(obstacles_.begin(), obstacles_.end(), Vec2{});
  world_.set_state(pos_.data(), vel_.data(), obstacles_.data());
  double u[2];
  for (int32_t i = 0; i < na; ++i) world_.observe_agent(i, obs_.data());
  for (int32_t i = 0; i < world_.n_pursuers(); ++i) {
    world_.observe_agent(i, obs_.data());
    policy_.act(i, obs_.data(), u);
  }
  for (size_t o = 0; o < obstacles_.size(); ++o) obstacles_[o] = Vec2{kFar + 10.0 * static_cast<double>(o), -kFar};
}

void Deployment::set_pose(int32_t drone, const DronePose& p) {
  auto reject = [&](const std::string& why) {
    ++status_.poses_rejected;
    invalid("pose of drone " + std::to_string(drone) + " rejected: " + why);
  };
  if (drone < 0 || drone >= n_drones())
    reject("drone = " + std::to_string(drone) + " is outside [0, " + std::to_string(n_drones()) + ")");
  if (!finite_all(p))
    reject("not finite (t " + num(p.t) + ", x " + num(p.x) + ", y " + num(p.y) + ", z " + num(p.z) + ", yaw " +
           num(p.yaw) + ")");
  const double xyz[3] = {p.x, p.y, p.z};
  static const char* axis[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    if (xyz[k] < cfg_.fence_min[k] - cfg_.pose_margin || xyz[k] > cfg_.fence_max[k] + cfg_.pose_margin)
      reject(std::string(axis[k]) + " = " + num(xyz[k]) + " is out of range: more than pose_margin " +
             num(cfg_.pose_margin) + " outside the fence [" + num(cfg_.fence_min[k]) + ", " + num(cfg_.fence_max[k]) +
             "]");
  }
  Drone& d = drones_[static_cast<size_t>(drone)];
  if (d.has_pose && p.t < d.pose.t)
    reject("time stamp t = " + num(p.t) + " is older than the previous pose's " + num(d.pose.t));
  // The controller's clock is the latest tick's now, and a caller sets the poses before the tick
  // whose now it has read, maybe after a stall: here, a pose stamped later than stale_hold_s +
  // max_pose_lead_s past the latest tick is refused (after a stall that long the drones hold
  // anyway); the next tick drops any pose stamped later than its own now + max_pose_lead_s.
  if (have_tick_ && p.t > last_now_ + cfg_.stale_hold_s + cfg_.max_pose_lead_s)
    reject("time stamp t = " + num(p.t) + " is in the future: later than the latest tick's now " + num(last_now_) +
           " + stale_hold_s " + num(cfg_.stale_hold_s) + " + max_pose_lead_s " + num(cfg_.max_pose_lead_s));
  if (d.has_pose) {
    // No drone moves faster than max_pose_speed: over any gap, however long, the pose can lie at
    // most max_pose_speed * gap from the previous accepted one. So a spoofed pose cannot teleport
    // a drone, and a true source that was rejected for a while is accepted again once the gap
    // covers the distance (the previous accepted pose does not move meanwhile).
    const double dist = distance3(p.x, p.y, p.z, d.pose.x, d.pose.y, d.pose.z);
    const double gap = p.t - d.pose.t;
    if (dist > cfg_.max_pose_speed * gap)
      reject("moved " + num(dist) + " m in " + num(gap) + " s from its previous pose: faster than max_pose_speed " +
             num(cfg_.max_pose_speed) + " m/s");
  }

  if (!d.has_pose) {
    d.vel = Vec2{};
  } else {
    const double gap = p.t - d.pose.t;
    if (gap > cfg_.stale_hold_s) {
      d.vel = Vec2{};  // after a gap the difference says nothing about the current velocity
    } else if (gap >= kMinPoseDt) {
      d.vel = Vec2{(p.x - d.pose.x) / gap, (p.y - d.pose.y) / gap};
    }  // else: the same instant again; keep the velocity
  }
  d.pose = p;
  d.has_pose = true;
  ++status_.poses_accepted;
}

void Deployment::set_obstacles(const double* xy, size_t n) {
  const size_t need = 2 * static_cast<size_t>(n_obstacles());
  if (n != need)
    invalid("obstacles: n = " + std::to_string(n) + " values, expected 2 * n_obstacles = " + std::to_string(need));
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(xy[i])) invalid("obstacles: xy[" + std::to_string(i) + "] = " + num(xy[i]) + " is not finite");
  for (size_t o = 0; o < obstacles_.size(); ++o)
    obstacles_[o] = Vec2{xy[2 * o] / cfg_.world_scale, xy[2 * o + 1] / cfg_.world_scale};
}

void Deployment::takeoff() {
  if (status_.estop) fail(Errc::state, "takeoff refused: the emergency stop is engaged (release it first)");
  for (int32_t i = 0; i < n_pursuers(); ++i) {
    Drone& d = drones_[static_cast<size_t>(i)];
    // A LANDED pursuer is re-armed only while its pose is fresh: one that landed because its
    // pose was lost must not take off by itself when the pose comes back later.
    if (d.mode == DeployMode::waiting || (d.mode == DeployMode::landed && have_tick_ && fresh(d, last_now_)))
      d.takeoff_pending = true;
  }
}

void Deployment::begin_land(Drone& d) {
  d.mode = DeployMode::land;
  d.takeoff_pending = false;
  d.tracking_failed = false;
  d.off_track_since = std::numeric_limits<double>::quiet_NaN();
}

void Deployment::land() {
  for (int32_t i = 0; i < n_pursuers(); ++i) {
    Drone& d = drones_[static_cast<size_t>(i)];
    d.takeoff_pending = false;
    if (d.mode == DeployMode::takeoff || d.mode == DeployMode::chase || d.mode == DeployMode::hold) begin_land(d);
  }
}

void Deployment::estop(bool engaged) {
  if (engaged) {
    for (int32_t i = 0; i < n_pursuers(); ++i) {
      Drone& d = drones_[static_cast<size_t>(i)];
      d.mode = DeployMode::estop;
      d.takeoff_pending = false;
      d.tracking_failed = false;
      d.off_track_since = std::numeric_limits<double>::quiet_NaN();
    }
  } else if (status_.estop) {
    for (int32_t i = 0; i < n_pursuers(); ++i) release_estop(drones_[static_cast<size_t>(i)]);
  }
  status_.estop = engaged;
}

void Deployment::release_estop(Drone& d) {
  if (!d.has_pose) {
    d.mode = DeployMode::waiting;
    return;
  }
  const bool is_fresh = have_tick_ && fresh(d, last_now_);
  if (is_fresh && pose_down(d)) {
    d.mode = DeployMode::landed;
    return;
  }
  // Airborne, or unknown: never LANDED on the setpoints' word. LAND from where the drone is
  // (a fresh pose), or with the setpoint on the ground (a stale pose may be a frozen source over
  // a drone that is down: ramping from its z would lift it).
  begin_land(d);
  d.has_setpoint = true;
  d.sx = std::clamp(d.pose.x, cfg_.fence_min[0], cfg_.fence_max[0]);
  d.sy = std::clamp(d.pose.y, cfg_.fence_min[1], cfg_.fence_max[1]);
  d.sz = is_fresh ? std::clamp(d.pose.z, cfg_.fence_min[2], cfg_.fence_max[2]) : cfg_.fence_min[2];
}

bool Deployment::step_limited(Drone& d, double x, double y, double z, DeploySetpoint& out) {
  // std::clamp passes NaN through and turns Inf into a fence corner: neither may reach a drone
  // (issue 12: a policy with extreme physics gave "CHASE setpoint (nan, nan, 0.5)"). The
  // setpoint stays at the previous one, finite because every earlier one passed here.
  if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z))) {
    ++status_.setpoints_rejected;
    out.vx = out.vy = 0.0;
    return false;
  }
  auto fence = [&](double& v, int k) { v = std::clamp(v, cfg_.fence_min[k], cfg_.fence_max[k]); };
  fence(x, 0);
  fence(y, 1);
  fence(z, 2);
  const double dx = x - d.sx, dy = y - d.sy, dz = z - d.sz;
  const double step = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (step > cfg_.max_step) {
    const double s = cfg_.max_step / step;
    x = d.sx + dx * s;
    y = d.sy + dy * s;
    z = d.sz + dz * s;
    // Both ends lie in the box, so the point does too, up to rounding; clamping again can only
    // move it closer to the previous setpoint.
    fence(x, 0);
    fence(y, 1);
    fence(z, 2);
  }
  out.vx = (x - d.sx) * cfg_.rate_hz;
  out.vy = (y - d.sy) * cfg_.rate_hz;
  d.sx = x;
  d.sy = y;
  d.sz = z;
  return true;
}

void Deployment::load_world() {
  const double inv = 1.0 / cfg_.world_scale;
  for (size_t i = 0; i < drones_.size(); ++i) {
    const Drone& d = drones_[i];
    if (d.has_pose) {
      pos_[i] = Vec2{d.pose.x * inv, d.pose.y * inv};
      vel_[i] = Vec2{d.vel.x * inv, d.vel.y * inv};
    } else {
      pos_[i] = Vec2{kFar + 10.0 * static_cast<double>(i), kFar};
      vel_[i] = Vec2{};
    }
  }
  world_.set_state(pos_.data(), vel_.data(), obstacles_.data());
}

void Deployment::check_tick(double now, const DeploySetpoint* out, size_t n_out) const {
  if (!std::isfinite(now)) invalid("now = " + num(now) + " is not finite");
  if (have_tick_ && now < last_now_)
    invalid("now = " + num(now) + " is earlier than the previous tick's " + num(last_now_));
  if (!out) fail(Errc::null_pointer, "setpoints is NULL");
  if (n_out < static_cast<size_t>(n_pursuers()))
    fail(Errc::buffer_too_small, "setpoints holds " + std::to_string(n_out) + " elements, needs n_pursuers = " +
                                     std::to_string(n_pursuers()));
}

void Deployment::drop_future_poses(double now) {
  for (Drone& d : drones_) {
    if (d.has_pose && d.pose.t > now + cfg_.max_pose_lead_s) {
      // Back to the pose the previous tick used (none before the first tick).
      d.has_pose = d.tick_has_pose;
      d.pose = d.tick_pose;
      d.vel = d.tick_vel;
      ++status_.poses_rejected;
    }
    d.tick_has_pose = d.has_pose;
    d.tick_pose = d.pose;
    d.tick_vel = d.vel;
  }
}

void Deployment::tick(double now, DeploySetpoint* out, size_t n_out) {
  check_tick(now, out, n_out);
  drop_future_poses(now);
  have_tick_ = true;
  last_now_ = now;
  ++status_.ticks;
  load_world();
  for (int32_t i = 0; i < n_pursuers(); ++i) tick_pursuer(i, now, out[i]);
}

void Deployment::tick_pursuer(int32_t i, double now, DeploySetpoint& sp) {
  Drone& d = drones_[static_cast<size_t>(i)];
  sp = DeploySetpoint{};
  sp.drone = i;
  const double age = d.has_pose ? now - d.pose.t : std::numeric_limits<double>::infinity();
  const bool is_fresh = age <= cfg_.stale_hold_s;
  start_takeoff_when_due(d, is_fresh, now);
  if (d.tracking_failed && d.mode == DeployMode::hold) begin_land(d);  // held one tick: now land
  follow_pose_age(d, age);
  if (is_fresh) {
    check_tracking(d, now);
  } else {
    d.off_track_since = std::numeric_limits<double>::quiet_NaN();  // nothing to compare with
  }
  sp.mode = move_setpoint(i, d, sp, now);
  report_position(d, sp);
}

void Deployment::check_tracking(Drone& d, double now) {
  if (d.mode != DeployMode::takeoff && d.mode != DeployMode::chase) {
    d.off_track_since = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  bool failed = now > d.airborne_by && pose_down(d);  // never left the ground (or fell back)
  if (!failed && d.mode == DeployMode::chase) {
    if (distance3(d.pose.x, d.pose.y, d.pose.z, d.sx, d.sy, d.sz) <= cfg_.max_tracking_error) {
      d.off_track_since = std::numeric_limits<double>::quiet_NaN();
    } else if (std::isnan(d.off_track_since)) {
      d.off_track_since = now;
    } else {
      failed = now - d.off_track_since > cfg_.tracking_timeout_s;
    }
  }
  if (!failed) return;
  d.mode = DeployMode::hold;
  d.tracking_failed = true;
  d.off_track_since = std::numeric_limits<double>::quiet_NaN();
  ++status_.tracking_failures;
}

void Deployment::start_takeoff_when_due(Drone& d, bool fresh, double now) {
  if (d.mode != DeployMode::waiting && d.mode != DeployMode::landed) return;
  if (d.has_pose) d.mode = DeployMode::landed;
  if (!d.takeoff_pending || !fresh) return;
  // Takeoff starts where the drone is (inside the fence) and ramps z from there.
  d.takeoff_pending = false;
  d.mode = DeployMode::takeoff;
  d.sx = std::clamp(d.pose.x, cfg_.fence_min[0], cfg_.fence_max[0]);
  d.sy = std::clamp(d.pose.y, cfg_.fence_min[1], cfg_.fence_max[1]);
  d.sz = std::clamp(d.pose.z, cfg_.fence_min[2], cfg_.fence_max[2]);
  d.has_setpoint = true;
  // It must be airborne once the ramp could have lifted it, plus tracking_timeout_s of slack.
  d.airborne_by = now + std::max(cfg_.altitude - d.sz, 0.0) / cfg_.takeoff_speed + cfg_.tracking_timeout_s;
  d.off_track_since = std::numeric_limits<double>::quiet_NaN();
  d.tracking_failed = false;
}

void Deployment::follow_pose_age(Drone& d, double age) {
  if (d.mode != DeployMode::takeoff && d.mode != DeployMode::chase && d.mode != DeployMode::hold) return;
  const bool fresh = age <= cfg_.stale_hold_s;
  if (age > cfg_.stale_land_s) {
    begin_land(d);
  } else if (!fresh) {
    d.mode = DeployMode::hold;
  } else if (d.mode == DeployMode::hold) {
    d.mode = d.sz >= cfg_.altitude ? DeployMode::chase : DeployMode::takeoff;
  }
}

DeployMode Deployment::move_setpoint(int32_t i, Drone& d, DeploySetpoint& sp, double now) {
  switch (d.mode) {
    case DeployMode::takeoff: {
      const double z = std::min(d.sz + cfg_.takeoff_speed / cfg_.rate_hz, cfg_.altitude);
      step_limited(d, d.sx, d.sy, z, sp);
      if (d.sz >= cfg_.altitude) d.mode = DeployMode::chase;
      return DeployMode::takeoff;
    }
    case DeployMode::chase: {
      double u[2];
      world_.observe_agent(i, obs_.data());
      policy_.act(i, obs_.data(), u);
      const Vec2 q = predict_position(world_.config(), false, pos_[static_cast<size_t>(i)],
                                      vel_[static_cast<size_t>(i)], u, cfg_.horizon_steps);
      if (!step_limited(d, q.x * cfg_.world_scale, q.y * cfg_.world_scale, cfg_.altitude, sp)) {
        // HOLD at the last finite setpoint; with a fresh pose the next tick tries CHASE again,
        // as after a stale pose's HOLD.
        d.mode = DeployMode::hold;
        return DeployMode::hold;
      }
      return DeployMode::chase;
    }
    case DeployMode::land: {
      const double z = std::max(d.sz - cfg_.land_speed / cfg_.rate_hz, cfg_.fence_min[2]);
      step_limited(d, d.sx, d.sy, z, sp);
      // Down when the ramp is and a fresh pose says so; with stale poses it stays LAND.
      if (d.sz <= cfg_.fence_min[2] && fresh(d, now) && pose_down(d)) d.mode = DeployMode::landed;
      return DeployMode::land;
    }
    default:  // waiting, landed, hold, estop: no motion
      return d.mode;
  }
}

void Deployment::report_position(const Drone& d, DeploySetpoint& sp) const {
  if (d.has_setpoint) {
    sp.x = d.sx;
    sp.y = d.sy;
    sp.z = d.sz;
  } else if (d.has_pose) {
    sp.x = std::clamp(d.pose.x, cfg_.fence_min[0], cfg_.fence_max[0]);
    sp.y = std::clamp(d.pose.y, cfg_.fence_min[1], cfg_.fence_max[1]);
    sp.z = std::clamp(d.pose.z, cfg_.fence_min[2], cfg_.fence_max[2]);
  }
}

DeployStatus Deployment::status() const {
  DeployStatus s = status_;
  s.n_mode.fill(0);
  for (int32_t i = 0; i < n_pursuers(); ++i) ++s.n_mode[static_cast<size_t>(drones_[static_cast<size_t>(i)].mode)];
  return s;
}

}  // namespace dener::core
