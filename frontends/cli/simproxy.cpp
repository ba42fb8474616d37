// `dener simproxy`: a simulated radio proxy and fleet, so that `dener deploy` can fly on one
// machine. It takes the setpoints of every pursuer from DDS, moves simulated drones toward them
// and publishes every drone's pose, in either wire mode.
//
// Pursuers follow their setpoints with first-order tracking (velocity (target - p) / tau) under
// a Crazyflie-like speed limit and an acceleration limit, in 3-D; z never goes below 0. Like a
// Crazyflie's commander watchdog, a drone without a new setpoint for 0.5 s levels out (here:
// hovers where it is) and after 2 s stops its motors; a native stop setpoint (mode LANDED or
// ESTOP) stops them at once. A drone with its motors off falls to the ground.
//
// The evader is simulated here (it takes no setpoints): it flees (--evader-script flee: away
// from the pursuers, weighted by 1/distance^2, and away from the arena's edges) or acts with
// an exported policy (--evader-policy: dener_policy_act on its own observation, built by a
// dener_world set to the simulated state; its force command u becomes a velocity by one step
// of the world's physics).
//
// Poses go out per drone, or (--poses mocap[:TOPIC], ros2 mode) as one motion_capture_tracking
// NamedPoseArray per tick holding every drone's body, as a motion-capture system publishes
// them; a drone deploy does not fly is then simply a body it does not know.
//
// Fault injection for tests: --stale-drone NAME --stale-after S stops publishing that drone's
// pose (for good, or for --stale-for seconds); --nan-drone NAME --nan-after S publishes NaN for
// its x; --estop-after S publishes an emergency stop; with --clock ros, --clock-freeze-after S
// pauses the simulation (for good, or for --clock-freeze-for seconds); with --use-services,
// --services-silent-after S takes the calls that come after S but neither applies nor answers
// them (a server that hangs).
//
// Services (--use-services, ros2 mode): simproxy answers Crazyswarm2's fleet-wide services as
// its server does (/all/takeoff, /all/land, /all/notify_setpoints_stop, /all/emergency) and its
// pursuers take them as a Crazyflie's commander does: streamed setpoints take precedence over
// high-level commands, so a takeoff or land that comes while a drone streams (since its last
// setpoint, until notify_setpoints_stop or its watchdog's 2 s) is ignored by that drone; a
// takeoff or land moves z linearly to the height over the duration, x and y held, and a
// landing's end stops the motors; notify_setpoints_stop makes a streaming drone hover at its
// last setpoint under high-level control; emergency stops every pursuer's motors for the rest
// of the run. Every call is logged and listed in the summary with the drones that took it.
//
// Time (--clock ros, ros2 mode): simproxy is the simulator, so it owns the time: each tick it
// publishes the simulated time on /clock (the sum of its steps, from 0), then the poses stamped
// with it, as a ROS 2 simulator with use_sim_time does. A pause stops the steps: nothing moves,
// and /clock and the poses' stamps stand still while they go on being published. Once a second it logs the pursuers'
// distances to the evader; --summary FILE writes what happened as JSON on exit (distances,
// setpoints received per drone and mode, mode changes, what arrived after the emergency stop).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "commands.hpp"
#include "dds_support.hpp"
#include "errors.hpp"
#include "policy_file.hpp"
#include "text_file.hpp"
#include "splitmix.hpp"

namespace dener_cli {

namespace {

using Vec3 = std::array<double, 3>;

double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// Scales v down to length at most m.
Vec3 clamp_norm(Vec3 v, double m) {
  const double n = norm(v);
  if (n > m && n > 0)
    for (double& c : v) c *= m / n;
  return v;
}

struct SimDrone {
  std::string name;
  bool evader = false;
  Vec3 p{}, v{};
  Vec3 target{};
  bool motors = false;
  double last_setpoint = -1e9;  // elapsed seconds of the last setpoint taken
  // Summary.
  int64_t setpoints = 0;
  int64_t by_mode[DENER_DEPLOY_MODE_COUNT] = {};
  int64_t after_estop = 0;                                // setpoints taken after estop + grace
  int64_t after_estop_moving[DENER_DEPLOY_MODE_COUNT] = {};  // ... by the mode they carried
  std::vector<std::pair<double, int32_t>> mode_changes;   // native: the setpoints' modes
  double max_speed_seen = 0;
  double stamp_min = INFINITY, stamp_max = -INFINITY;  // of the setpoints taken
  // --use-services: what commands the drone, as a Crazyflie's commander has it.
  bool low_level = false;   // streaming setpoints: high-level commands are ignored
  bool high_level = false;  // following a high-level command: z from hl_z0 to hl_z1 over hl_duration
  double hl_t0 = 0, hl_duration = 0, hl_z0 = 0, hl_z1 = 0;
  bool hl_land = false;     // the command is a landing: motors off at its end
  bool locked = false;      // /all/emergency: motors off for good
};

// A service call simproxy answered (--use-services), for the log and the summary.
struct ServiceCallRecord {
  double t = 0;  // when it was taken
  dener_dds_service_request req{};
  std::vector<std::string> applied_to, ignored_by;  // the pursuers that took it, and those that did not
  double replied = -1;  // when the reply went out; -1: not (yet)
};

// The evader's policy: a world that mirrors the simulation, for the observation alone.
class EvaderPolicy {
 public:
  EvaderPolicy(const std::string& path, size_t n_drones, size_t n_evaders, double scale)
      : scale_(scale),
        policy_(load_policy(resolve_policy_path(path), "evader policy")),
        cfg_(fleet_config(policy_, n_drones, n_evaders)),
        world_(dener::WorldConfig(cfg_)),
        info_(world_.info()) {
    obs_.assign(static_cast<size_t>(info_.n_agents * info_.obs_stride), 0.0);
    pos_.assign(static_cast<size_t>(2 * info_.n_agents), 0.0);
    vel_.assign(pos_.size(), 0.0);
    // Obstacles the simulation does not have are put far away (out of any sensing range; an
    // MPE observation still lists them, far off).
    obstacles_.assign(static_cast<size_t>(2 * info_.n_obstacles), 1e3);
  }

  void set_obstacles(const std::vector<double>& xy_m) {
    for (size_t i = 0; i < xy_m.size() && i < obstacles_.size(); ++i) obstacles_[i] = xy_m[i] / scale_;
  }

  // The desired velocity (m/s) of agent `agent` (an evader: n_pursuers + k), drones in agent
  // order (pursuers first).
  Vec3 velocity(const std::vector<SimDrone*>& agents, int32_t agent) {
    for (size_t i = 0; i < agents.size(); ++i) {
      for (int k = 0; k < 2; ++k) {
        pos_[2 * i + static_cast<size_t>(k)] = agents[i]->p[static_cast<size_t>(k)] / scale_;
        vel_[2 * i + static_cast<size_t>(k)] = agents[i]->v[static_cast<size_t>(k)] / scale_;
      }
    }
    world_.set_state(pos_, vel_, obstacles_);  // a world without obstacles: an empty span, none set
    world_.observe(obs_);
    const size_t stride = static_cast<size_t>(info_.obs_stride);
    const auto row = std::span<const double>(obs_).subspan(static_cast<size_t>(agent) * stride, stride);
    const std::array<double, 2> u = policy_.act(agent, row);
    // One step of the world's physics from the current velocity: v' = v (1 - damping) + a u dt / m.
    const size_t a = static_cast<size_t>(agent);
    Vec3 v{};
    for (size_t k = 0; k < 2; ++k)
      v[k] = vel_[2 * a + k] * (1 - cfg_.damping) + cfg_.evader_accel * u[k] / cfg_.mass * cfg_.dt;
    v = clamp_norm(v, cfg_.evader_max_speed);
    for (double& c : v) c *= scale_;
    return v;
  }

 private:
  // The policy's world config, once its agents are checked against --drones and --evader.
  static dener_world_config fleet_config(const dener::Policy& policy, size_t n_drones, size_t n_evaders) {
    const dener_world_config cfg = policy.world_config().c();
    if (static_cast<size_t>(cfg.n_pursuers + cfg.n_evaders) != n_drones ||
        static_cast<size_t>(cfg.n_evaders) != n_evaders)
      throw UsageError("--evader-policy: the policy's world has " + std::to_string(cfg.n_pursuers) + " pursuers and " +
                       std::to_string(cfg.n_evaders) + " evader(s); --drones names " + std::to_string(n_drones) +
                       " drones, " + std::to_string(n_evaders) + " of them evaders");
    return cfg;
  }

  double scale_;
  dener::Policy policy_;
  dener_world_config cfg_;
  dener::World world_;
  dener_world_info info_;
  std::vector<double> obs_, pos_, vel_, obstacles_;
};

// Scripted flight away from the pursuers (repulsion 1/d^2 each) and from the edges of the
// square [-L, L]^2 (repulsion growing as the edge nears), at `speed`.
Vec3 flee_velocity(const SimDrone& e, const std::vector<SimDrone>& drones, double arena, double speed) {
  Vec3 dir{};
  for (const SimDrone& d : drones) {
    if (d.evader) continue;
    const double dx = e.p[0] - d.p[0], dy = e.p[1] - d.p[1];
    const double d2 = std::max(dx * dx + dy * dy, 1e-4);
    dir[0] += dx / d2;
    dir[1] += dy / d2;
  }
  for (size_t k = 0; k < 2; ++k) {
    const double lo = e.p[k] + arena, hi = arena - e.p[k];  // distances to the two edges
    dir[k] += 1.0 / std::max(lo * lo, 1e-3) - 1.0 / std::max(hi * hi, 1e-3);
  }
  const double n = std::hypot(dir[0], dir[1]);
  if (n < 1e-9) return {0, 0, 0};
  return {speed * dir[0] / n, speed * dir[1] / n, 0.0};
}

// The service calls of the summary, in the order they were taken.
nlohmann::ordered_json calls_json(const std::vector<ServiceCallRecord>& calls) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const ServiceCallRecord& c : calls) {
    nlohmann::ordered_json j;
    j["t"] = c.t;
    j["service"] = dener_dds_service_name(c.req.service);
    j["seq"] = c.req.seq;
    j["group_mask"] = c.req.group_mask;
    j["height"] = c.req.height;
    j["duration"] = c.req.duration;
    j["remain_valid_ms"] = c.req.remain_valid_ms;
    j["applied_to"] = c.applied_to;
    j["ignored_by"] = c.ignored_by;
    j["replied"] = c.replied >= 0 ? nlohmann::ordered_json(c.replied) : nlohmann::ordered_json(nullptr);
    a.push_back(j);
  }
  return a;
}

nlohmann::ordered_json summary_json(const SimproxyOptions& opt, const std::vector<SimDrone>& drones,
                                    const std::vector<std::array<double, 3>>& dist, double estop_t,
                                    const std::string& end, double elapsed, double sim_time,
                                    const std::vector<ServiceCallRecord>& calls, int64_t dropped) {
  nlohmann::ordered_json j;
  j["command"] = "simproxy";
  j["mode"] = opt.mode;
  j["poses"] = opt.poses;
  j["clock"] = opt.clock;
  const std::string ros_node = resolve_ros_node(opt.ros_node, opt.mode, !opt.security.empty(), "dener_simproxy");
  j["ros_node"] = ros_node.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json("/" + ros_node);
  // --clock ros: the last time published on /clock (the simulated seconds flown).
  j["clock_s"] = opt.clock == "ros" ? nlohmann::ordered_json(sim_time) : nlohmann::ordered_json(nullptr);
  j["services"] = opt.use_services ? calls_json(calls) : nlohmann::ordered_json(nullptr);
  j["services_dropped"] = dropped;  // --services-silent-after: calls taken, neither applied nor answered
  j["rate_hz"] = opt.rate;
  j["elapsed_s"] = elapsed;
  j["end"] = end;
  j["estop_t"] = estop_t >= 0 ? nlohmann::ordered_json(estop_t) : nlohmann::ordered_json(nullptr);
  j["estop_grace_s"] = opt.estop_grace;
  j["faults"] = {{"stale_drone", opt.stale_drone}, {"stale_after", opt.stale_after}, {"stale_for", opt.stale_for},
                 {"nan_drone", opt.nan_drone}, {"nan_after", opt.nan_after}, {"estop_after", opt.estop_after},
                 {"clock_freeze_after", opt.clock_freeze_after}, {"clock_freeze_for", opt.clock_freeze_for}};
  nlohmann::ordered_json ds = nlohmann::ordered_json::array();
  for (const SimDrone& d : drones) {
    nlohmann::ordered_json r;
    r["name"] = d.name;
    r["role"] = d.evader ? "evader" : "pursuer";
    r["final"] = {{"x", d.p[0]}, {"y", d.p[1]}, {"z", d.p[2]}, {"motors", d.motors}};
    r["max_speed"] = d.max_speed_seen;
    if (!d.evader) {
      r["setpoints"] = d.setpoints;
      // When the last setpoint came (seconds into the run; null: none).
      r["last_setpoint_t"] = d.setpoints > 0 ? nlohmann::ordered_json(d.last_setpoint) : nlohmann::ordered_json(nullptr);
      // The sender's stamps of the setpoints taken (realtime, or with --clock ros simulated seconds).
      r["setpoint_stamps"] = d.setpoints > 0 ? nlohmann::ordered_json{{"min", d.stamp_min}, {"max", d.stamp_max}}
                                             : nlohmann::ordered_json(nullptr);
      nlohmann::ordered_json bm = nlohmann::ordered_json::object();
      nlohmann::ordered_json am = nlohmann::ordered_json::object();
      for (int32_t k = 0; k < DENER_DEPLOY_MODE_COUNT; ++k) {
        bm[deploy_mode_name(k)] = d.by_mode[k];
        am[deploy_mode_name(k)] = d.after_estop_moving[k];
      }
      r["setpoints_by_mode"] = bm;  // native only (ros2 setpoints carry no mode: all WAITING)
      r["after_estop"] = d.after_estop;
      r["after_estop_by_mode"] = am;
      nlohmann::ordered_json mc = nlohmann::ordered_json::array();
      for (const auto& [t, m] : d.mode_changes) mc.push_back({{"t", t}, {"mode", deploy_mode_name(m)}});
      r["mode_changes"] = mc;
    }
    ds.push_back(r);
  }
  j["drones"] = ds;
  nlohmann::ordered_json dj = nlohmann::ordered_json::array();
  for (const auto& s : dist) dj.push_back({{"t", s[0]}, {"min", s[1]}, {"mean", s[2]}});
  j["distance"] = dj;
  return j;
}

// The simulated drones named by --drones, the evaders marked, once the names are checked.
std::vector<SimDrone> make_fleet(const SimproxyOptions& opt) {
  const size_t n = opt.drones.size();
  for (size_t i = 0; i < n; ++i)
    if (index_of(opt.drones, opt.drones[i]) != static_cast<int32_t>(i))
      throw UsageError("drone '" + opt.drones[i] + "' is named twice");
  std::vector<SimDrone> drones(n);
  for (const std::string& e : opt.evaders)
    if (index_of(opt.drones, e) < 0) throw UsageError("--evader '" + e + "' is not one of --drones");
  for (size_t i = 0; i < n; ++i) {
    drones[i].name = opt.drones[i];
    drones[i].evader = index_of(opt.evaders, opt.drones[i]) >= 0;
  }
  for (const auto& [flag, name] : {std::pair<const char*, const std::string&>{"--stale-drone", opt.stale_drone},
                                   std::pair<const char*, const std::string&>{"--nan-drone", opt.nan_drone}})
    if (!name.empty() && index_of(opt.drones, name) < 0)
      throw UsageError(std::string(flag) + " '" + name + "' is not one of --drones");
  return drones;
}

// Start positions: given, or drawn (seeded) in [-0.8 L, 0.8 L]^2 at least 0.3 m apart. The
// pursuers stand on the ground; the evader hovers at --evader-z from the start.
void place_drones(const SimproxyOptions& opt, std::vector<SimDrone>& drones) {
  const size_t n = drones.size();
  if (!opt.start.empty() && opt.start.size() != 2 * n)
    throw UsageError("--start gives " + std::to_string(opt.start.size()) + " numbers; " + std::to_string(n) +
                     " drones need " + std::to_string(2 * n) + " (x,y each)");
  SplitMix64 rng(opt.seed);
  for (size_t i = 0; i < n; ++i) {
    SimDrone& d = drones[i];
    if (!opt.start.empty()) {
      d.p = {opt.start[2 * i], opt.start[2 * i + 1], 0.0};
    } else {
      for (int tries = 0; tries < 1000; ++tries) {
        d.p = {rng.uniform(-0.8 * opt.arena, 0.8 * opt.arena), rng.uniform(-0.8 * opt.arena, 0.8 * opt.arena), 0.0};
        bool ok = true;
        for (size_t k = 0; k < i; ++k)
          if (std::hypot(d.p[0] - drones[k].p[0], d.p[1] - drones[k].p[1]) < 0.3) ok = false;
        if (ok) break;
      }
    }
    if (d.evader) {
      d.p[2] = opt.evader_z;
      d.motors = true;
    }
    d.target = d.p;
  }
}

// The evader's policy of --evader-policy, or none (scripted flight).
std::unique_ptr<EvaderPolicy> make_evader_policy(const SimproxyOptions& opt, const std::vector<SimDrone>& drones) {
  if (opt.evader_policy.empty()) return nullptr;
  const size_t n = drones.size(), n_evaders = opt.evaders.size();
  auto evader_policy = std::make_unique<EvaderPolicy>(opt.evader_policy, n, n_evaders, opt.scale);
  if (!opt.obstacles.empty()) evader_policy->set_obstacles(opt.obstacles);
  // The policy's agent order is pursuers first, then evaders: --drones must list them so.
  for (size_t i = 0; i + n_evaders < n; ++i)
    if (drones[i].evader) throw UsageError("--evader-policy: list the evader(s) last in --drones (the policy's order)");
  return evader_policy;
}

// The simulation loop: per tick() the fault of --estop-after, the setpoints in, one step of
// every drone's flight, the poses out (with the pose faults) and the per-second report.
class SimProxy {
 public:
  // t0: the monotonic clock's reading at the run's start, from which tick() counts.
  SimProxy(const SimproxyOptions& opt, std::vector<SimDrone> drones, std::unique_ptr<EvaderPolicy> evader_policy,
           dener_dds_node* node, EventLog& log, bool mocap, double t0)
      : realtime_origin_(dener_dds_clock_realtime() - (dener_dds_clock_monotonic() - t0)),
        opt_(opt), drones_(std::move(drones)), evader_policy_(std::move(evader_policy)), node_(node), log_(log),
        mocap_(mocap),
        stale_idx_(opt.stale_drone.empty() ? -1 : index_of(opt.drones, opt.stale_drone)),
        nan_idx_(opt.nan_drone.empty() ? -1 : index_of(opt.drones, opt.nan_drone)), period_(1.0 / opt.rate) {
    for (SimDrone& d : drones_)  // the policy's order: pursuers, then evaders
      if (!d.evader) agents_.push_back(&d);
    for (SimDrone& d : drones_)
      if (d.evader) agents_.push_back(&d);
  }

  // One period, t seconds into the run. Returns false at a signal or the end of --duration.
  bool tick(double t) {
    if (g_signal != 0) {
      end_ = signal_name(g_signal);
      exit_status_ = 128 + g_signal;
      log_.line(true, "%s: stopping", end_.c_str());
      return false;
    }
    if (opt_.duration > 0 && t >= opt_.duration) return false;
    // The step is the time since the last tick, not the nominal period: the poses go out
    // stamped with the time they are published, so a tick that comes late (and the one that
    // follows it closely, RateClock catching up) must move the drones by as much time as their
    // stamps say, or deploy sees a pose move 20 ms worth in 0.2 ms and rejects it as too fast.
    // At most 5 periods (after a stall the drones move less than the stamps say: never too fast).
    dt_ = last_t_ < 0 ? period_ : std::clamp(t - last_t_, 0.0, 5 * period_);
    last_t_ = t;
    if (paused(t)) dt_ = 0;  // --clock-freeze-after: the simulation (and its time) stands still
    sim_time_ += dt_;
    // Every pose of the tick carries the tick's instant, the one dt_ was measured at (as a
    // mocap frame does): stamped at each publish call instead, a tick preempted between two
    // drones' poses sent poses whose stamps were 0.5 ms apart for 10 ms of motion, rejected
    // as too fast. With --clock ros the node stamps them with its (simulated) time.
    pose_stamp_ = opt_.clock == "ros" ? 0.0 : realtime_origin_ + t;
    if (opt_.clock == "ros") check_dds(dener_dds_clock_publish(node_, sim_time_), "dener_dds_clock_publish");
    publish_estop_when_due(t);
    for (size_t i = 0; i < drones_.size(); ++i) take_setpoint(i, t);
    if (opt_.use_services) serve(t);
    for (SimDrone& d : drones_) fly(d, desired_velocity(d, t));
    publish_poses(t);
    if (t >= next_report_) {
      next_report_ += 1.0;
      report(t);
    }
    return true;
  }

  // The --summary file; returns the exit status.
  int finish() const {
    if (!opt_.summary_path.empty())
      write_text_file(opt_.summary_path,
                      summary_json(opt_, drones_, distances_, estop_t_, end_, log_.elapsed(), sim_time_, calls_,
                                   calls_unanswered_)
                              .dump(2) +
                          "\n");
    return exit_status_;
  }

 private:
  // Fault (--clock ros): whether the simulation is paused at t (logged when it pauses and resumes).
  bool paused(double t) {
    if (opt_.clock_freeze_after < 0 || t < opt_.clock_freeze_after) return false;
    const bool on = opt_.clock_freeze_for < 0 || t < opt_.clock_freeze_after + opt_.clock_freeze_for;
    if (on && !freeze_logged_) log_.line(true, "simulation paused at simulated %.3f s (--clock-freeze-after)", sim_time_);
    if (!on && !resume_logged_) log_.line(true, "simulation runs again from simulated %.3f s (--clock-freeze-for)", sim_time_);
    freeze_logged_ = freeze_logged_ || on;
    resume_logged_ = resume_logged_ || !on;
    return on;
  }

  // Fault: the emergency stop (sent three times, a tick apart: a lost one must not pass
  // unnoticed by the test).
  void publish_estop_when_due(double t) {
    if (!(opt_.estop_after >= 0 && t >= opt_.estop_after && estop_sent_ < 3)) return;
    const dener_status st = dener_dds_estop_publish(node_, 1, "dener simproxy --estop-after");
    if (st == DENER_ERR_STATE) {  // --security: this enclave's permissions do not grant the stop
      if (estop_sent_ == 0) log_.line(true, "--estop-after: not sent: %s", dener_dds_last_error());
      estop_sent_ = 3;
      return;
    }
    check_dds(st, "dener_dds_estop_publish");
    if (estop_sent_++ == 0) {
      estop_t_ = t;
      log_.line(true, "EMERGENCY STOP published on %s", topic_name(node_, DENER_DDS_TOPIC_ESTOP, 0).c_str());
    }
  }

  // Pursuer i's newest setpoint, if a new one came: its target, or (native stop) motors off.
  void take_setpoint(size_t i, double t) {
    SimDrone& d = drones_[i];
    dener_dds_setpoint sp{};
    int32_t fresh = 0;
    check_dds(dener_dds_setpoint_take(node_, static_cast<int32_t>(i), &sp, &fresh), "dener_dds_setpoint_take");
    if (!fresh || d.evader) return;
    const int32_t m = sp.mode >= 0 && sp.mode < DENER_DEPLOY_MODE_COUNT ? sp.mode : 0;
    ++d.setpoints;
    ++d.by_mode[m];
    d.stamp_min = std::min(d.stamp_min, sp.stamp);
    d.stamp_max = std::max(d.stamp_max, sp.stamp);
    if (d.mode_changes.empty() || d.mode_changes.back().second != m) d.mode_changes.emplace_back(t, m);
    if (estop_t_ >= 0 && t > estop_t_ + opt_.estop_grace) {
      ++d.after_estop;
      ++d.after_estop_moving[m];
    }
    d.last_setpoint = t;
    if (d.locked) return;  // /all/emergency: the motors stay off
    d.low_level = true;    // a streamed setpoint takes the drone from any high-level command
    d.high_level = false;
    if (opt_.mode == "native" && (m == DENER_DEPLOY_LANDED || m == DENER_DEPLOY_ESTOP)) {
      if (d.motors) log_.line(false, "%s: stop setpoint (%s): motors off", d.name.c_str(), deploy_mode_name(m));
      d.motors = false;
      return;
    }
    if (!d.motors) log_.line(false, "%s: motors on", d.name.c_str());
    d.motors = true;
    d.target = {sp.x, sp.y, sp.z};
  }

  // The velocity drone d heads for: the evader's flight; a pursuer's setpoint tracking, or,
  // as the commander watchdog has it, hover after 0.5 s without a setpoint and motors off
  // after 2 s (then the returned velocity is unused).
  Vec3 desired_velocity(SimDrone& d, double t) {
    Vec3 v_des{};
    if (d.evader) {
      v_des = evader_velocity(d);
    } else if (d.motors && d.high_level) {
      v_des = high_level_velocity(d, t);
    } else if (d.motors && t - d.last_setpoint > 2.0) {
      log_.line(false, "%s: no setpoint for 2 s: motors off", d.name.c_str());
      d.motors = false;
    } else if (d.motors && t - d.last_setpoint > 0.5) {
      v_des = {0, 0, 0};  // levelled out: hover
    } else if (d.motors) {
      for (size_t k = 0; k < 3; ++k) v_des[k] = (d.target[k] - d.p[k]) / opt_.tau;
      v_des = clamp_norm(v_des, opt_.max_speed);
    }
    return v_des;
  }

  // --use-services: a high-level command's z at t (linear from hl_z0 to hl_z1), tracked like a
  // setpoint; a landing's end stops the motors.
  Vec3 high_level_velocity(SimDrone& d, double t) {
    const double f = d.hl_duration > 0 ? std::clamp((t - d.hl_t0) / d.hl_duration, 0.0, 1.0) : 1.0;
    d.target[2] = d.hl_z0 + f * (d.hl_z1 - d.hl_z0);
    if (d.hl_land && f >= 1.0 && d.p[2] <= d.hl_z1 + 0.02) {
      d.motors = false;
      d.high_level = false;
      log_.line(false, "%s: landed (high-level land): motors off", d.name.c_str());
      return {0, 0, 0};
    }
    Vec3 v{};
    for (size_t k = 0; k < 3; ++k) v[k] = (d.target[k] - d.p[k]) / opt_.tau;
    return clamp_norm(v, opt_.max_speed);
  }

  // --use-services: every request that came, applied to the pursuers and answered; answers a
  // client's reader is not matched for yet go out on a later tick (for at most 1 s).
  void serve(double t) {
    dener_dds_service_request req{};
    int32_t fresh = 0;
    for (;;) {
      check_dds(dener_dds_service_request_take(node_, &req, &fresh), "dener_dds_service_request_take");
      if (!fresh) break;
      if (opt_.services_silent_after >= 0 && t >= opt_.services_silent_after) {
        ++calls_unanswered_;
        log_.line(true, "%s (request %lld): neither applied nor answered (--services-silent-after)",
                  dener_dds_service_name(req.service), static_cast<long long>(req.seq));
        continue;
      }
      calls_.push_back(apply(req, t));
      unanswered_.push_back(calls_.size() - 1);
    }
    for (size_t k = 0; k < unanswered_.size();) {
      ServiceCallRecord& c = calls_[unanswered_[k]];
      const dener_status st = dener_dds_service_reply_send(node_, &c.req);
      if (st == DENER_ERR_STATE && t - c.t < 1.0) {
        ++k;  // no reader of the client's yet: next tick
        continue;
      }
      if (st == DENER_OK) {
        c.replied = t;
      } else {
        log_.line(true, "%s: no reply sent: %s", dener_dds_service_name(c.req.service), dener_dds_last_error());
      }
      unanswered_.erase(unanswered_.begin() + static_cast<std::ptrdiff_t>(k));
    }
  }

  // One request applied to every pursuer (a Crazyflie in any group: simproxy has no groups).
  ServiceCallRecord apply(const dener_dds_service_request& req, double t) {
    ServiceCallRecord c;
    c.t = t;
    c.req = req;
    // libdener_dds hands a request over as it came: a takeoff or land to a height that is not
    // finite is ignored by every drone (it would fly them to NaN), as the log says.
    const bool finite = std::isfinite(req.height) && std::isfinite(req.duration);
    if (!finite)
      log_.line(true, "%s (request %lld): height %g, duration %g: not finite, ignored", dener_dds_service_name(req.service),
                static_cast<long long>(req.seq), req.height, req.duration);
    for (SimDrone& d : drones_) {
      if (d.evader) continue;
      // A Crazyflie's commander: streamed setpoints preempt high-level commands until
      // notify_setpoints_stop, or "a significant amount of time" without one (crazyflie_py's
      // notifySetpointsStop docstring; here its watchdog's 2 s). An emergency stop makes every
      // later command ignored until a restart (its emergency docstring).
      const bool streaming = d.low_level && t - d.last_setpoint <= 2.0;
      bool took = true;
      switch (req.service) {
        case DENER_DDS_SERVICE_TAKEOFF:
        case DENER_DDS_SERVICE_LAND:
          took = finite && !d.locked && !streaming && (req.service == DENER_DDS_SERVICE_TAKEOFF || d.motors);
          if (took) {
            d.motors = true;
            d.low_level = false;
            d.high_level = true;
            d.hl_land = req.service == DENER_DDS_SERVICE_LAND;
            d.hl_t0 = t;
            d.hl_duration = req.duration;
            d.hl_z0 = d.p[2];
            d.hl_z1 = req.height;
            d.target = {d.p[0], d.p[1], d.p[2]};
          }
          break;
        case DENER_DDS_SERVICE_NOTIFY_SETPOINTS_STOP:
          if (d.low_level && d.motors) {  // hover at the last setpoint, high-level
            d.high_level = true;
            d.hl_land = false;
            d.hl_t0 = t;
            d.hl_duration = 0;
            d.hl_z0 = d.hl_z1 = d.target[2];
          }
          d.low_level = false;
          break;
        default:  // emergency
          d.motors = false;
          d.locked = true;
          d.low_level = d.high_level = false;
          break;
      }
      (took ? c.applied_to : c.ignored_by).push_back(d.name);
    }
    log_.line(true, "%s (request %lld): height %.2f m, duration %.2f s, group_mask %d, remain_valid %u ms; taken by %zu "
                    "pursuer(s), ignored by %zu%s",
              dener_dds_service_name(req.service), static_cast<long long>(req.seq), req.height, req.duration,
              req.group_mask, req.remain_valid_ms, c.applied_to.size(), c.ignored_by.size(),
              c.ignored_by.empty() ? "" : " (streaming setpoints, landed, or emergency-stopped)");
    return c;
  }

  // The evader's velocity: its policy's or the scripted flight's, holding --evader-z.
  Vec3 evader_velocity(const SimDrone& d) {
    Vec3 v_des{};
    if (evader_policy_) {
      const auto it = std::find(agents_.begin(), agents_.end(), &d);
      v_des = evader_policy_->velocity(agents_, static_cast<int32_t>(it - agents_.begin()));
    } else {
      v_des = flee_velocity(d, drones_, opt_.arena, opt_.evader_speed);
    }
    v_des[2] = (opt_.evader_z - d.p[2]) / opt_.tau;
    return clamp_norm(v_des, opt_.evader_policy.empty() ? opt_.evader_speed : 1e9);
  }

  // One step of dt_: toward v_des within --max-accel, or falling with the motors off; never
  // below the ground.
  void fly(SimDrone& d, const Vec3& v_des) const {
    if (!d.motors && !d.evader) {
      // Falling (or standing) on the ground.
      d.v = {0, 0, d.p[2] > 0 ? -1.0 : 0.0};
    } else {
      Vec3 dv{};
      for (size_t k = 0; k < 3; ++k) dv[k] = v_des[k] - d.v[k];
      dv = clamp_norm(dv, opt_.max_accel * dt_);
      for (size_t k = 0; k < 3; ++k) d.v[k] += dv[k];
    }
    for (size_t k = 0; k < 3; ++k) d.p[k] += d.v[k] * dt_;
    if (d.p[2] < 0) {
      d.p[2] = 0;
      d.v[2] = std::max(d.v[2], 0.0);
    }
    d.max_speed_seen = std::max(d.max_speed_seen, std::hypot(d.v[0], d.v[1]));
  }

  // Every drone's pose out: per drone, or (mocap) one frame of every body.
  void publish_poses(double t) {
    std::vector<const char*> names;
    std::vector<dener_dds_pose> poses;
    for (size_t i = 0; i < drones_.size(); ++i) {
      dener_dds_pose p{};
      if (!pose_of(i, t, &p)) continue;
      if (mocap_) {
        names.push_back(drones_[i].name.c_str());
        poses.push_back(p);
      } else {
        p.stamp = pose_stamp_;
        check_dds(dener_dds_pose_publish(node_, static_cast<int32_t>(i), &p), "dener_dds_pose_publish");
      }
    }
    if (mocap_)
      check_dds(dener_dds_mocap_publish(node_, names.data(), poses.data(), poses.size(), pose_stamp_),
                "dener_dds_mocap_publish");
  }

  // Drone i's pose into *p, unless --stale-after has stopped it (false); NaN x after --nan-after.
  bool pose_of(size_t i, double t, dener_dds_pose* p) {
    const SimDrone& d = drones_[i];
    if (static_cast<int32_t>(i) == stale_idx_ && opt_.stale_after >= 0 && t >= opt_.stale_after) {
      if (opt_.stale_for < 0 || t < opt_.stale_after + opt_.stale_for) {
        if (!stale_logged_) log_.line(true, "%s: pose no longer published (--stale-after)", d.name.c_str());
        stale_logged_ = true;
        return false;
      }
      if (!stale_back_logged_) log_.line(true, "%s: pose published again (--stale-for)", d.name.c_str());
      stale_back_logged_ = true;
    }
    p->x = d.p[0];
    p->y = d.p[1];
    p->z = d.p[2];
    p->yaw = 0.0;
    if (static_cast<int32_t>(i) == nan_idx_ && opt_.nan_after >= 0 && t >= opt_.nan_after) {
      if (!nan_logged_) log_.line(true, "%s: publishing NaN poses (--nan-after)", d.name.c_str());
      nan_logged_ = true;
      p->x = NAN;
    }
    return true;
  }

  // Once a second: the pursuers' distances to the evader(s), for the log and the summary.
  void report(double t) {
    double dmin = INFINITY, dsum = 0;
    int cnt = 0;
    for (const SimDrone& e : drones_)
      if (e.evader)
        for (const SimDrone& d : drones_)
          if (!d.evader) {
            const double dd = std::hypot(d.p[0] - e.p[0], d.p[1] - e.p[1]);
            dmin = std::min(dmin, dd);
            dsum += dd;
            ++cnt;
          }
    if (cnt > 0) {
      distances_.push_back({t, dmin, dsum / cnt});
      log_.line(opt_.verbose, "distance of the pursuers to the evader: min %.3f m, mean %.3f m", dmin, dsum / cnt);
    }
  }

  const double realtime_origin_;  // the realtime clock at the run's start (tick time 0)
  const SimproxyOptions& opt_;
  std::vector<SimDrone> drones_;
  std::vector<SimDrone*> agents_;  // the policy's order: pursuers, then evaders
  std::unique_ptr<EvaderPolicy> evader_policy_;
  dener_dds_node* node_;
  EventLog& log_;
  const bool mocap_;  // --poses mocap: one NamedPoseArray per tick
  const int32_t stale_idx_, nan_idx_;
  const double period_;   // 1 / --rate
  double dt_ = 0;         // this tick's step: the time since the last one
  double pose_stamp_ = 0;  // the stamp of this tick's poses (0: the node's now)
  double last_t_ = -1;
  double sim_time_ = 0;   // --clock ros: the simulated time, the sum of the steps
  bool freeze_logged_ = false, resume_logged_ = false;
  double estop_t_ = -1, next_report_ = 1.0;
  int estop_sent_ = 0;
  bool stale_logged_ = false, stale_back_logged_ = false, nan_logged_ = false;
  std::vector<std::array<double, 3>> distances_;
  std::vector<ServiceCallRecord> calls_;  // --use-services: every call taken
  std::vector<size_t> unanswered_;        // ... of those, the ones not answered yet
  int64_t calls_unanswered_ = 0;          // --services-silent-after: the calls taken and dropped
  std::string end_ = "duration";
  int exit_status_ = 0;
};

}  // namespace

int run_simproxy(const SimproxyOptions& opt) {
  const double t0 = dener_dds_clock_monotonic();
  const PoseSource poses = parse_pose_source(opt.poses, opt.mode);
  const int32_t clock_source = parse_clock_source(opt.clock, opt.mode);
  const std::string ros_node = resolve_ros_node(opt.ros_node, opt.mode, !opt.security.empty(), "dener_simproxy");
  const int32_t services = parse_services(opt.use_services, opt.mode);
  std::vector<SimDrone> drones = make_fleet(opt);
  place_drones(opt, drones);
  std::unique_ptr<EvaderPolicy> evader_policy = make_evader_policy(opt, drones);

  const DdsNodePtr node =
      make_dds_node(dds_enum_value("mode", opt.mode), DENER_DDS_PROXY, DENER_DDS_SETPOINT_POSITION,
                    dds_domain(opt.domain), dds_config_uri(opt.dds_config), opt.drones, opt.security, poses,
                    clock_source, ros_node, services);
  EventLog log(opt.log_path, "dener simproxy", t0);
  const size_t n_evaders = opt.evaders.size();
  const bool mocap = poses.source == DENER_DDS_POSES_MOCAP;
  log.line(true, "%zu drones (%zu evader%s, %s), %s mode, domain %u, %.3g Hz; poses on %s%s, setpoints from %s ..%s",
           drones.size(), n_evaders, n_evaders == 1 ? "" : "s", evader_policy ? "policy" : "scripted flee",
           opt.mode.c_str(), dds_domain(opt.domain), opt.rate, topic_name(node.get(), DENER_DDS_TOPIC_POSE, 0).c_str(),
           mocap ? " (one NamedPoseArray of every drone per tick)" : " ..",
           topic_name(node.get(), DENER_DDS_TOPIC_SETPOINT, 0).c_str(),
           clock_source == DENER_DDS_CLOCK_ROS ? "; simulated time on /clock (rt/clock)" : "");
  if (!ros_node.empty())
    log.line(true, "ROS 2 graph: node /%s on ros_discovery_info (ros2 node list)", ros_node.c_str());
  if (opt.use_services)
    log.line(true, "serving %s, %s, %s and %s as Crazyswarm2's server", dener_dds_service_name(DENER_DDS_SERVICE_TAKEOFF),
             dener_dds_service_name(DENER_DDS_SERVICE_LAND), dener_dds_service_name(DENER_DDS_SERVICE_NOTIFY_SETPOINTS_STOP),
             dener_dds_service_name(DENER_DDS_SERVICE_EMERGENCY));

  SimProxy sim(opt, std::move(drones), std::move(evader_policy), node.get(), log, mocap, t0);
  const SignalGuard signals;
  RateClock clock(opt.rate);
  while (sim.tick(dener_dds_clock_monotonic() - t0)) clock.wait();
  return sim.finish();
}

}  // namespace dener_cli
