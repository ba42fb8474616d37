// `dener deploy`: the ground station. It holds every drone's latest pose (from DDS), runs the
// deployment controller of dener.h (dener_deploy_*) at a fixed rate, and streams each pursuer's
// setpoint over DDS to the radio proxy (Crazyswarm2's server in ros2 mode, `dener simproxy` or
// any native proxy). Every safety rule (geofence, max step, stale pose -> hold -> land, NaN /
// out-of-range rejection, emergency stop, z ramps) is the controller's; this file only moves
// data between it and DDS and reports what happened.
//
// Per tick: emergency-stop messages, then every drone's newest pose (dener_deploy_pose_set; a
// rejected one is logged), then dener_deploy_tick, then one setpoint per pursuer in TAKEOFF,
// CHASE, HOLD or LAND. In native mode a LANDED or ESTOP pursuer gets a stop setpoint (its mode
// tells the proxy to cut the motors); in ros2 mode nothing is sent for it (Crazyswarm2 has no
// stop topic; without setpoints the Crazyflie's commander watchdog levels it out after 0.5 s
// and stops the motors after 2 s).
//
// Poses come from each drone's own topic or (--poses mocap[:TOPIC], ros2 mode) from
// motion_capture_tracking's NamedPoseArray, whose bodies libdener_dds hands over per drone by
// name: either way they take the same path into the controller and meet the same checks.
//
// Time: the controller runs on CLOCK_MONOTONIC; a pose's time is its receive time minus its age.
// With --clock ros (ros2 mode) libdener_dds measures that age in the simulated time of /clock
// (plus the time since /clock last moved, so that a stopped simulation makes poses stale) and
// stamps the setpoints with /clock's time; a pose that comes before any /clock is rejected.
//
// Takeoff and landing are streamed (the controller ramps z), unless --use-services (ros2 mode)
// flies them with Crazyswarm2's high-level commands, through its fleet-wide ROS 2 services:
//  - takeoff: once every pursuer has a fresh pose, /all/takeoff (the altitude, over the time
//    the controller's ramp takes from the fence's floor); on its reply the controller starts
//    its takeoff, whose ramp is then not sent (the Crazyflies fly it themselves); from CHASE on
//    the setpoints stream. No server matched or no reply within kServiceTimeout (2 s each): no
//    takeoff, the run ends with exit status 1.
//  - landing every pursuer (SIGINT/SIGTERM, --duration): /all/notify_setpoints_stop (the
//    setpoints stop, so that the Crazyflies take high-level commands again), then on its reply
//    /all/land (to the floor, over the time of the controller's ramp down from the altitude);
//    the controller's landing runs as without services (its LAND -> LANDED still comes from the
//    poses), its setpoints not sent. If either call fails (notify_setpoints_stop within
//    kNotifyTimeout, 0.25 s, before a Crazyflie's watchdog would level it out; land within 2 s,
//    the drones hovering meanwhile), the setpoints of the controller's landing stream again, as
//    without services.
//  - an engaged emergency stop: /all/emergency (motors off); its failure is logged.
//  - one pursuer landing alone (stale pose, tracking failure) and the takeoffs of SIGUSR1 stay
//    streamed: they concern some drones only, and /all/ would land or lift every one
//    (Crazyswarm2's per-drone /<name>/land is not used).
// SIGINT/SIGTERM or --duration: every pursuer lands, then the program exits 0 (duration) or
// 130/143 (signal); a second signal ends it at once. SIGUSR1 is
// the operator's re-arm: dener_deploy_takeoff, which takes off the LANDED pursuers whose poses
// are fresh (after a stale-pose landing, a tracking failure or a released emergency stop; a
// drone never takes off again by itself).
//
// The log says when each drone's pose source is found (its first accepted pose), lost (no pose
// for longer than stale_hold_s) and back, and which pursuer failed tracking and why.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>  // getpid, for the log's SIGUSR1 line

#include "commands.hpp"
#include "dds_support.hpp"
#include "errors.hpp"
#include "policy_file.hpp"
#include "service_calls.hpp"
#include "text_file.hpp"

namespace dener_cli {

namespace {

struct ModeChange {
  double t;
  int32_t mode;
};

// What the summary reports of one drone.
struct DroneRecord {
  std::string name;
  bool pursuer = true;
  int64_t poses_accepted = 0;
  int64_t poses_rejected = 0;
  std::string first_rejection;
  double last_rejection_log = -1e9;
  int64_t rejections_since_log = 0;
  std::vector<ModeChange> modes;  // pursuers: every change of dener_deploy_mode
  int64_t sent[DENER_DEPLOY_MODE_COUNT] = {};
  bool have_pose = false;
  double x = 0, y = 0, z = 0;  // the latest accepted pose
  double pose_t = 0;           // its time stamp (the controller's clock)
  bool lost = false;           // the latest pose older than stale_hold_s (logged once)
  double prev_sp_z = NAN;      // for vz of full-state setpoints
  double sp_x = NAN, sp_y = NAN, sp_z = NAN;  // the previous tick's setpoint (tracking reports)
  bool high_level = false;  // --use-services: taking off by /all/takeoff (its TAKEOFF not streamed)
};

// How long a service call may wait for a matched server, then for its reply (seconds).
// Crazyswarm2's server answers once it has broadcast the command (15 repeats 1 ms apart by
// default, crazyflies.yaml all.broadcasts). The drones are on the ground (takeoff), hovering
// under high-level control (land) or stopped (emergency) while they wait: 2 s.
constexpr double kServiceTimeout = 2.0;
// notify_setpoints_stop is sent when the setpoints stop: a Crazyflie that does not get it levels
// out 0.5 s after its last setpoint and stops its motors after 2 s (its commander's watchdog),
// so the streamed landing must take over well before, should the call fail.
constexpr double kNotifyTimeout = 0.25;
constexpr size_t kNoCall = static_cast<size_t>(-1);

struct DistanceSample {
  double t, min, mean;
};

dener::DeployConfig make_config(const DeployOptions& opt, const dener::Policy& policy, double arena) {
  dener::DeployConfig config = policy.deploy_config();
  dener_deploy_config& cfg = config.c();
  cfg.rate_hz = opt.rate;
  cfg.altitude = opt.z;
  cfg.world_scale = opt.scale;
  if (opt.fence.size() == 6) {
    for (int k = 0; k < 3; ++k) {
      cfg.fence_min[k] = opt.fence[static_cast<size_t>(k)];
      cfg.fence_max[k] = opt.fence[static_cast<size_t>(k) + 3];
    }
  } else {
    // The default fence is the arena at scale 1: scale it with the arena.
    cfg.fence_min[0] = cfg.fence_min[1] = -arena * opt.scale;
    cfg.fence_max[0] = cfg.fence_max[1] = arena * opt.scale;
  }
  if (opt.max_step) cfg.max_step = *opt.max_step;
  if (opt.stale_hold) cfg.stale_hold_s = *opt.stale_hold;
  if (opt.stale_land) cfg.stale_land_s = *opt.stale_land;
  if (opt.takeoff_speed) cfg.takeoff_speed = *opt.takeoff_speed;
  if (opt.land_speed) cfg.land_speed = *opt.land_speed;
  if (opt.horizon) cfg.horizon_steps = *opt.horizon;
  if (opt.max_pose_lead) cfg.max_pose_lead_s = *opt.max_pose_lead;
  if (opt.max_pose_speed) cfg.max_pose_speed = *opt.max_pose_speed;
  if (opt.max_tracking_error) cfg.max_tracking_error = *opt.max_tracking_error;
  if (opt.tracking_timeout) cfg.tracking_timeout_s = *opt.tracking_timeout;
  if (opt.landed_z) cfg.landed_z = *opt.landed_z;
  return config;
}

nlohmann::ordered_json summary_json(const DeployOptions& opt, const std::vector<DroneRecord>& drones,
                                    const std::vector<DistanceSample>& dist, const dener_deploy_status& st,
                                    double estop_t, const std::string& end, double elapsed,
                                    const ServiceCalls* calls) {
  nlohmann::ordered_json j;
  j["command"] = "deploy";
  j["mode"] = opt.mode;
  j["setpoint"] = opt.setpoint;
  j["poses"] = opt.poses;
  j["clock"] = opt.clock;
  const std::string ros_node = resolve_ros_node(opt.ros_node, opt.mode, !opt.security.empty(), "dener_deploy");
  j["ros_node"] = ros_node.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json("/" + ros_node);
  // --use-services: every call, in the order started, with its outcome; else null.
  j["services"] = calls ? calls->json() : nlohmann::ordered_json(nullptr);
  j["rate_hz"] = opt.rate;
  j["elapsed_s"] = elapsed;
  j["end"] = end;
  j["ticks"] = st.ticks;
  j["poses_accepted"] = st.poses_accepted;
  j["poses_rejected"] = st.poses_rejected;
  j["tracking_failures"] = st.tracking_failures;
  j["estop"] = {{"engaged", st.estop != 0},
                {"t", estop_t >= 0 ? nlohmann::ordered_json(estop_t) : nlohmann::ordered_json(nullptr)}};
  nlohmann::ordered_json ds = nlohmann::ordered_json::array();
  for (const DroneRecord& d : drones) {
    nlohmann::ordered_json r;
    r["name"] = d.name;
    r["role"] = d.pursuer ? "pursuer" : "evader";
    r["poses_accepted"] = d.poses_accepted;
    r["poses_rejected"] = d.poses_rejected;
    r["first_rejection"] = d.first_rejection;
    if (d.pursuer) {
      r["final_mode"] = deploy_mode_name(d.modes.empty() ? DENER_DEPLOY_WAITING : d.modes.back().mode);
      nlohmann::ordered_json m = nlohmann::ordered_json::array();
      for (const ModeChange& c : d.modes) m.push_back({{"t", c.t}, {"mode", deploy_mode_name(c.mode)}});
      r["modes"] = m;
      nlohmann::ordered_json sent = nlohmann::ordered_json::object();
      for (int32_t k = 0; k < DENER_DEPLOY_MODE_COUNT; ++k) sent[deploy_mode_name(k)] = d.sent[k];
      r["setpoints_sent"] = sent;
    }
    ds.push_back(r);
  }
  j["drones"] = ds;
  nlohmann::ordered_json dj = nlohmann::ordered_json::array();
  for (const DistanceSample& s : dist) dj.push_back({{"t", s.t}, {"min", s.min}, {"mean", s.mean}});
  j["distance"] = dj;
  return j;
}

// Every drone's name, pursuers first, once --pursuers, --evader and --obstacles are checked
// against the policy's world.
std::vector<std::string> fleet_names(const DeployOptions& opt, const dener_world_config& wcfg) {
  if (static_cast<int32_t>(opt.pursuers.size()) != wcfg.n_pursuers)
    throw UsageError("--pursuers names " + std::to_string(opt.pursuers.size()) + " drones; the policy flies " +
                     std::to_string(wcfg.n_pursuers) + " pursuers");
  if (static_cast<int32_t>(opt.evaders.size()) != wcfg.n_evaders)
    throw UsageError("--evader names " + std::to_string(opt.evaders.size()) + " drones; the policy's world has " +
                     std::to_string(wcfg.n_evaders) + " evader(s)");
  std::vector<std::string> names = opt.pursuers;
  names.insert(names.end(), opt.evaders.begin(), opt.evaders.end());
  for (size_t i = 0; i < names.size(); ++i)
    if (index_of(names, names[i]) != static_cast<int32_t>(i)) throw UsageError("drone '" + names[i] + "' is named twice");
  // A policy that learnt with obstacles must see them: without their positions it sees none
  // (they sit far away), and its pursuers were seen parking in the fence's corners (issue 15).
  if (wcfg.n_obstacles > 0 && opt.obstacles.empty())
    throw UsageError("the policy's world has " + std::to_string(wcfg.n_obstacles) +
                     " obstacles: give their positions with --obstacles x1,y1,... (metres)");
  if (!opt.obstacles.empty() && opt.obstacles.size() != 2 * static_cast<size_t>(wcfg.n_obstacles))
    throw UsageError("--obstacles gives " + std::to_string(opt.obstacles.size()) + " numbers; the policy's world has " +
                     std::to_string(wcfg.n_obstacles) + " obstacles (x,y each)");
  return names;
}

// The deployment controller, with the obstacles of --obstacles. Options it rejects are a
// usage error.
dener::Deployment make_controller(const DeployOptions& opt, dener::Policy& policy, const dener::DeployConfig& cfg) {
  dener::Deployment deploy = [&] {
    try {
      return dener::Deployment(policy, cfg);
    } catch (const dener::Error& e) {
      throw UsageError(std::string("the controller rejects the options: ") + e.what());
    }
  }();
  if (!opt.obstacles.empty()) deploy.set_obstacles(opt.obstacles);
  return deploy;
}

// The opening lines of the log: the policy and the controller's limits, the DDS topics.
void log_start(EventLog& log, const DeployOptions& opt, const std::string& policy_path,
               const dener::DeployConfig& config, const dener_world_config& wcfg, dener_dds_node* node) {
  const dener_deploy_config& cfg = config.c();
  log.line(true, "policy %s: %zu pursuers (%s .. %s), evader %s; %.3g Hz, z %.2f m, fence [%.2f, %.2f] x [%.2f, %.2f] x "
                 "[%.2f, %.2f] m, max step %.2f m",
           policy_path.c_str(), opt.pursuers.size(), opt.pursuers.front().c_str(), opt.pursuers.back().c_str(),
           opt.evaders.front().c_str(), cfg.rate_hz, cfg.altitude, cfg.fence_min[0], cfg.fence_max[0], cfg.fence_min[1],
           cfg.fence_max[1], cfg.fence_min[2], cfg.fence_max[2], cfg.max_step);
  const bool mocap = opt.poses != "per-drone";
  log.line(true, "DDS %s mode, domain %u: setpoints on %s .., poses from %s%s, emergency stop on %s; %s", opt.mode.c_str(),
           dds_domain(opt.domain), topic_name(node, DENER_DDS_TOPIC_SETPOINT, 0).c_str(),
           topic_name(node, DENER_DDS_TOPIC_POSE, 0).c_str(),
           mocap ? " (motion_capture_tracking NamedPoseArray, bodies matched by drone name)" : " ..",
           topic_name(node, DENER_DDS_TOPIC_ESTOP, 0).c_str(),
           opt.clock == "ros" ? "stamps and pose ages in the simulated time of /clock (rt/clock)"
                              : "stamps on the system clock");
  const std::string ros_node = resolve_ros_node(opt.ros_node, opt.mode, !opt.security.empty(), "dener_deploy");
  if (!ros_node.empty())
    log.line(true, "ROS 2 graph: node /%s on ros_discovery_info (ros2 node list)", ros_node.c_str());
  if (opt.use_services)
    log.line(true, "takeoff and landing through Crazyswarm2's services %s, %s then %s; %s on the emergency stop",
             dener_dds_service_name(DENER_DDS_SERVICE_TAKEOFF),
             dener_dds_service_name(DENER_DDS_SERVICE_NOTIFY_SETPOINTS_STOP),
             dener_dds_service_name(DENER_DDS_SERVICE_LAND), dener_dds_service_name(DENER_DDS_SERVICE_EMERGENCY));
  log.line(false, "%d obstacles; poses: rejected if stamped > %.3g s ahead or faster than %.3g m/s; tracking: %.2f m "
                  "for %.2g s; on the ground below %.2f m; SIGUSR1 (pid %ld) takes off the landed pursuers again",
           wcfg.n_obstacles, cfg.max_pose_lead_s, cfg.max_pose_speed, cfg.max_tracking_error, cfg.tracking_timeout_s, cfg.landed_z,
           static_cast<long>(getpid()));
}

// The ground station's loop: one tick() per period moves data between DDS and the controller
// and records what happened for the log and the summary.
class GroundStation {
 public:
  GroundStation(const DeployOptions& opt, const dener_deploy_config& cfg, const std::vector<std::string>& names,
                dener::Deployment& deploy, dener_dds_node* node, EventLog& log)
      : opt_(opt), cfg_(cfg), deploy_(deploy), node_(node), log_(log), n_pursuers_(opt.pursuers.size()),
        drones_(names.size()), sps_(n_pursuers_),
        calls_(opt.use_services ? std::make_unique<ServiceCalls>(node, log) : nullptr),
        // Landing from the fence's top at land_speed, plus slack for poses that come back late.
        land_timeout_((cfg.fence_max[2] - cfg.fence_min[2]) / cfg.land_speed + 3.0) {
    for (size_t i = 0; i < names.size(); ++i) {
      drones_[i].name = names[i];
      drones_[i].pursuer = i < n_pursuers_;
    }
  }

  // One period at monotonic time `now`, t seconds into the run. Returns false once every
  // pursuer is down after the land command (or the landing timed out).
  bool tick(double now, double t) {
    take_estop(t);
    rearm_when_asked(now);
    for (size_t i = 0; i < drones_.size(); ++i) take_pose(i, t);
    if (calls_) step_services(now, t);
    const dener_deploy_status before = deploy_.status();
    deploy_.tick(now, sps_);
    const dener_deploy_status after = deploy_.status();
    if (after.poses_rejected != before.poses_rejected)  // the tick dropped poses from the future
      log_.line(true, "%" PRId64 " pose(s) stamped more than %.3g s after this tick's clock dropped",
                after.poses_rejected - before.poses_rejected, cfg_.max_pose_lead_s);
    if (after.tracking_failures != before.tracking_failures) report_tracking_failures(now);
    for (size_t i = 0; i < drones_.size(); ++i) watch_pose_source(i, now);
    for (size_t i = 0; i < n_pursuers_; ++i) send_setpoint(i, t);
    if (t >= next_report_) {
      next_report_ += 1.0;
      report(t);
    }
    land_when_due(t);
    return !(landing_ && landing_over(t));
  }

  // Without --use-services the controller takes off at once (from each pursuer's first fresh
  // pose); with it, step_services starts it on /all/takeoff's reply.
  void start() {
    if (!calls_) deploy_.takeoff();
  }

  // The closing log line and the --summary file; returns the exit status.
  int finish() {
    const dener_deploy_status st = deploy_.status();
    log_.line(true, "%" PRId64 " ticks, poses %" PRId64 " accepted, %" PRId64 " rejected%s", st.ticks,
              st.poses_accepted, st.poses_rejected, estop_t_ >= 0 ? ", emergency stop engaged" : "");
    if (!opt_.summary_path.empty())
      write_text_file(opt_.summary_path,
                      summary_json(opt_, drones_, distances_, st, estop_t_, end_, log_.elapsed(), calls_.get()).dump(2) +
                          "\n");
    return exit_status_;
  }

 private:
  // Emergency stop: an engage stops every chase setpoint now; a release leaves the drones
  // landed (flying again needs a new `dener deploy`).
  void take_estop(double t) {
    int32_t engaged = 0, released = 0;
    check_dds(dener_dds_estop_take(node_, &engaged, &released), "dener_dds_estop_take");
    if (engaged && !estop_) {
      deploy_.estop(true);
      estop_ = true;
      estop_t_ = t;
      log_.line(true, "EMERGENCY STOP received on %s: no chase setpoint from now on",
                topic_name(node_, DENER_DDS_TOPIC_ESTOP, 0).c_str());
      if (calls_) {  // the motors off through Crazyswarm2 (ros2 mode sends no stop setpoint)
        dener_dds_service_request req{};
        req.service = DENER_DDS_SERVICE_EMERGENCY;
        calls_->start(req, t, kServiceTimeout);
      }
    } else if (released && !engaged && estop_) {
      deploy_.estop(false);
      estop_ = false;
      log_.line(true, "emergency stop released: drones on the ground by their poses stay LANDED, the others LAND "
                      "until their poses say they are down (SIGUSR1 takes off again)");
    }
  }

  // --use-services: the calls one step on, and what their outcomes mean for the flight.
  void step_services(double now, double t) {
    calls_->poll(t);
    if (takeoff_call_ == kNoCall) {
      bool all_fresh = true;
      for (size_t i = 0; i < n_pursuers_; ++i) all_fresh = all_fresh && pose_fresh(drones_[i], now);
      if (!all_fresh || estop_ || landing_) return;
      dener_dds_service_request req{};
      req.service = DENER_DDS_SERVICE_TAKEOFF;
      req.height = cfg_.altitude;
      req.duration = (cfg_.altitude - cfg_.fence_min[2]) / cfg_.takeoff_speed;  // the controller's ramp
      log_.line(true, "every pursuer has a pose: takeoff to %.2f m over %.2f s", req.height, req.duration);
      takeoff_call_ = calls_->start(req, t, kServiceTimeout);
    }
    const ServiceCalls::State takeoff = calls_->state(takeoff_call_);
    if (takeoff == ServiceCalls::State::replied && !took_off_ && !landing_ && !estop_) {
      took_off_ = true;
      for (size_t i = 0; i < n_pursuers_; ++i) drones_[i].high_level = true;
      deploy_.takeoff();
    } else if (takeoff == ServiceCalls::State::failed && !landing_) {
      log_.line(true, "takeoff refused: %s failed; nothing flies, exiting",
                dener_dds_service_name(DENER_DDS_SERVICE_TAKEOFF));
      landing_ = true;
      landing_t_ = t;
      end_ = "takeoff refused";
      exit_status_ = 1;
    }
    if (notify_call_ != kNoCall && land_call_ == kNoCall &&
        calls_->state(notify_call_) == ServiceCalls::State::replied) {
      dener_dds_service_request req{};
      req.service = DENER_DDS_SERVICE_LAND;
      req.height = cfg_.fence_min[2];
      req.duration = (cfg_.altitude - cfg_.fence_min[2]) / cfg_.land_speed;  // the controller's ramp
      land_call_ = calls_->start(req, t, kServiceTimeout);
    }
    const bool failed = (notify_call_ != kNoCall && calls_->state(notify_call_) == ServiceCalls::State::failed) ||
                        (land_call_ != kNoCall && calls_->state(land_call_) == ServiceCalls::State::failed);
    if (failed && high_level_landing_) {
      high_level_landing_ = false;
      log_.line(true, "the landing through the services failed: streaming the landing setpoints instead");
    }
  }

  // Whether drone d's latest accepted pose is fresh at `now` (the controller's rule).
  bool pose_fresh(const DroneRecord& d, double now) const { return d.have_pose && now - d.pose_t <= cfg_.stale_hold_s; }

  // SIGUSR1: dener_deploy_takeoff, which arms the LANDED pursuers whose poses are fresh (and
  // the WAITING ones); logged with the pursuers it concerns.
  void rearm_when_asked(double now) {
    if (!g_rearm) return;
    g_rearm = 0;
    if (estop_ || landing_) {
      log_.line(true, "SIGUSR1: takeoff refused, %s", estop_ ? "the emergency stop is engaged" : "landing to exit");
      return;
    }
    std::string armed, not_armed;
    for (size_t i = 0; i < n_pursuers_; ++i) {
      const DroneRecord& d = drones_[i];
      if (sps_[i].mode != DENER_DEPLOY_LANDED && sps_[i].mode != DENER_DEPLOY_WAITING) continue;
      const bool fresh = pose_fresh(d, now);
      std::string& list = fresh || sps_[i].mode == DENER_DEPLOY_WAITING ? armed : not_armed;
      list += (list.empty() ? "" : ", ") + d.name;
    }
    deploy_.takeoff();
    log_.line(true, "SIGUSR1: takeoff for %s%s%s", armed.empty() ? "no pursuer" : armed.c_str(),
              not_armed.empty() ? "" : "; not for ", not_armed.empty() ? "" : (not_armed + " (no fresh pose)").c_str());
  }

  // Which pursuers failed tracking on this tick, and why: those that went HOLD from TAKEOFF or
  // CHASE with a fresh pose (the controller counted them in tracking_failures).
  void report_tracking_failures(double now) {
    for (size_t i = 0; i < n_pursuers_; ++i) {
      const DroneRecord& d = drones_[i];
      const int32_t was = d.modes.empty() ? DENER_DEPLOY_WAITING : d.modes.back().mode;
      const bool fresh = pose_fresh(d, now);
      if (sps_[i].mode != DENER_DEPLOY_HOLD || (was != DENER_DEPLOY_CHASE && was != DENER_DEPLOY_TAKEOFF) || !fresh)
        continue;
      if (d.z <= cfg_.fence_min[2] + cfg_.landed_z) {
        log_.line(true, "%s: tracking failure: still on the ground (pose z %.2f m) after the takeoff ramp and %.2g s; "
                        "holding, then landing", d.name.c_str(), d.z, cfg_.tracking_timeout_s);
      } else {
        const double err = std::sqrt((d.x - d.sp_x) * (d.x - d.sp_x) + (d.y - d.sp_y) * (d.y - d.sp_y) +
                                     (d.z - d.sp_z) * (d.z - d.sp_z));
        log_.line(true, "%s: tracking failure: pose (%.2f, %.2f, %.2f) %.2f m from its setpoint (%.2f, %.2f, %.2f), "
                        "over %.2f m for more than %.2g s; holding, then landing",
                  d.name.c_str(), d.x, d.y, d.z, err, d.sp_x, d.sp_y, d.sp_z, cfg_.max_tracking_error,
                  cfg_.tracking_timeout_s);
      }
    }
  }

  // A drone's pose source: found (its first accepted pose), lost (none for longer than
  // stale_hold_s), back (a pose again after it was lost).
  void watch_pose_source(size_t i, double now) {
    DroneRecord& d = drones_[i];
    if (!d.have_pose || d.lost || pose_fresh(d, now)) return;
    d.lost = true;
    log_.line(true, "%s: pose source lost (its latest pose is %.2f s old)", d.name.c_str(), now - d.pose_t);
  }

  // Every pose of drone i that came since the last tick into the controller, oldest first:
  // each is checked there on its own, so a flood of bad samples (from a faulty or hostile
  // writer) cannot hide the good ones between them.
  void take_pose(size_t i, double t) {
    dener_dds_pose batch[DENER_DDS_POSE_HISTORY];
    size_t n = 0;
    do {
      check_dds(dener_dds_pose_take_all(node_, static_cast<int32_t>(i), batch, DENER_DDS_POSE_HISTORY, &n),
                "dener_dds_pose_take_all");
      for (size_t k = 0; k < n; ++k) offer_pose(i, batch[k], t);
    } while (n == DENER_DDS_POSE_HISTORY);
  }

  void offer_pose(size_t i, const dener_dds_pose& p, double t) {
    DroneRecord& d = drones_[i];
    dener_deploy_pose dp{};
    // The measurement time on this process's clock: the receive time minus the age the stamp
    // gives. A stamp ahead of our clock (negative age) stays ahead: the controller rejects one beyond
    // max_pose_lead_s (a spoofed +30 s stamp used to count as age 0, issue 15).
    //
    // With --clock ros the age is NaN until /clock has come: such a pose has no place in time.
    if (opt_.pose_time != "receive" && !std::isfinite(p.age)) {
      log_rejection(d, t, "no time for its stamp yet: no /clock has come (--clock ros)");
      return;
    }
    dp.t = opt_.pose_time == "receive" ? p.received : p.received - p.age;
    dp.x = p.x;
    dp.y = p.y;
    dp.z = p.z;
    dp.yaw = p.yaw;
    try {
      deploy_.set_pose(static_cast<int32_t>(i), dp);
    } catch (const dener::Error& e) {
      log_rejection(d, t, e.what());
      return;
    }
    ++d.poses_accepted;
    // A pose of the same instant again (a paused simulation republishing its state, --clock ros)
    // does not bring a lost source back.
    const bool newer = !d.have_pose || dp.t > d.pose_t;
    if (!d.have_pose) {
      log_.line(true, "pose source for %s found at (%.2f, %.2f, %.2f)", d.name.c_str(), p.x, p.y, p.z);
    } else if (d.lost && newer) {
      log_.line(true, "%s: pose source back after %.2f s at (%.2f, %.2f, %.2f)", d.name.c_str(), dp.t - d.pose_t, p.x,
                p.y, p.z);
    }
    d.have_pose = true;
    if (newer) d.lost = false;
    d.pose_t = dp.t;
    d.x = p.x;
    d.y = p.y;
    d.z = p.z;
  }

  // A rejected pose (NaN/Inf, outside the fence + margin, time going backwards): logged at
  // once the first time, then at most once a second with a count.
  void log_rejection(DroneRecord& d, double t, const std::string& why) {
    ++d.poses_rejected;
    ++d.rejections_since_log;
    if (d.first_rejection.empty()) d.first_rejection = why;
    if (t - d.last_rejection_log >= 1.0) {
      log_.line(true, "%s: pose rejected (%" PRId64 " since the last report): %s", d.name.c_str(),
                d.rejections_since_log, why.c_str());
      d.last_rejection_log = t;
      d.rejections_since_log = 0;
    }
  }

  // Pursuer i's setpoint of this tick to the proxy, if its mode flies (or, native, stops).
  void send_setpoint(size_t i, double t) {
    const dener_deploy_setpoint& s = sps_[i];
    DroneRecord& d = drones_[i];
    record_mode(d, s, t);
    d.sp_x = s.x;
    d.sp_y = s.y;
    d.sp_z = s.z;
    // --use-services: what a high-level command flies is not streamed (a setpoint would take
    // the Crazyflie back from it).
    if (s.mode != DENER_DEPLOY_TAKEOFF) d.high_level = false;
    if ((s.mode == DENER_DEPLOY_TAKEOFF && d.high_level) || (s.mode == DENER_DEPLOY_LAND && high_level_landing_)) {
      d.prev_sp_z = NAN;
      return;
    }
    const bool fly = s.mode == DENER_DEPLOY_TAKEOFF || s.mode == DENER_DEPLOY_CHASE || s.mode == DENER_DEPLOY_HOLD ||
                     s.mode == DENER_DEPLOY_LAND;
    const bool stop = s.mode == DENER_DEPLOY_LANDED || s.mode == DENER_DEPLOY_ESTOP;
    if (!fly && !(stop && opt_.mode == "native")) {
      d.prev_sp_z = NAN;
      return;
    }
    dener_dds_setpoint out{};
    out.x = s.x;
    out.y = s.y;
    out.z = s.z;
    out.yaw = s.yaw;
    out.vx = fly ? s.vx : 0.0;
    out.vy = fly ? s.vy : 0.0;
    out.vz = fly && std::isfinite(d.prev_sp_z) ? (s.z - d.prev_sp_z) * cfg_.rate_hz : 0.0;
    out.mode = s.mode;
    d.prev_sp_z = fly ? s.z : NAN;
    check_dds(dener_dds_setpoint_publish(node_, static_cast<int32_t>(i), &out), "dener_dds_setpoint_publish");
    ++d.sent[s.mode];
  }

  // A pursuer's mode changes, for the summary; the changes to anything but CHASE and TAKEOFF
  // are logged loud.
  void record_mode(DroneRecord& d, const dener_deploy_setpoint& s, double t) {
    const int32_t was = d.modes.empty() ? DENER_DEPLOY_WAITING : d.modes.back().mode;
    if (d.modes.empty() || was != s.mode) {
      d.modes.push_back({t, s.mode});
      if (was != s.mode)
        log_.line(s.mode != DENER_DEPLOY_CHASE && s.mode != DENER_DEPLOY_TAKEOFF, "%s: %s -> %s at (%.2f, %.2f, %.2f)",
                  d.name.c_str(), deploy_mode_name(was), deploy_mode_name(s.mode), s.x, s.y, s.z);
    }
  }

  // Once a second: the fleet status (native) and a line of distances to the evader(s).
  void report(double t) {
    if (opt_.mode == "native") publish_status();
    double dmin = INFINITY, dsum = 0;
    int n = 0;
    for (size_t e = n_pursuers_; e < drones_.size(); ++e)
      for (size_t i = 0; i < n_pursuers_; ++i)
        if (drones_[e].have_pose && drones_[i].have_pose) {
          const double dd = std::hypot(drones_[i].x - drones_[e].x, drones_[i].y - drones_[e].y);
          dmin = std::min(dmin, dd);
          dsum += dd;
          ++n;
        }
    const dener_deploy_status st = deploy_.status();
    const std::string counts = mode_counts(st);
    if (n > 0) {
      distances_.push_back({t, dmin, dsum / n});
      log_.line(false, "distance to the evader: min %.3f m, mean %.3f m; %s; poses %" PRId64 " ok, %" PRId64 " rejected",
                dmin, dsum / n, counts.c_str(), st.poses_accepted, st.poses_rejected);
    } else {
      log_.line(false, "waiting for poses; %s", counts.c_str());
    }
  }

  void publish_status() {
    std::vector<int32_t> modes(drones_.size(), DENER_DEPLOY_WAITING);
    for (size_t i = 0; i < n_pursuers_; ++i) modes[i] = sps_[i].mode;
    check_dds(dener_dds_status_publish(node_, estop_ ? 1 : 0, modes.data(), modes.size()), "dener_dds_status_publish");
  }

  // "CHASE 4 HOLD 1": how many pursuers are in each mode that has any.
  static std::string mode_counts(const dener_deploy_status& st) {
    std::string counts;
    for (int32_t k = 0; k < DENER_DEPLOY_MODE_COUNT; ++k)
      if (st.n_mode[k] > 0)
        counts += std::string(counts.empty() ? "" : " ") + deploy_mode_name(k) + " " + std::to_string(st.n_mode[k]);
    return counts;
  }

  // Winding down: a signal or the end of --duration lands everyone (streamed).
  void land_when_due(double t) {
    if (landing_ || !(g_signal != 0 || (opt_.duration > 0 && t >= opt_.duration))) return;
    landing_ = true;
    landing_t_ = t;
    if (g_signal != 0) {
      end_ = signal_name(g_signal);
      exit_status_ = 128 + g_signal;
    }
    deploy_.land();
    log_.line(true, "%s: landing every pursuer", end_ == "duration" ? "--duration reached" : end_.c_str());
    // --use-services, once a takeoff went out (even unanswered: the drones may be climbing) and
    // no emergency stop cut the motors: the setpoints stop, then the high-level landing.
    if (calls_ && takeoff_call_ != kNoCall && calls_->state(takeoff_call_) != ServiceCalls::State::failed && !estop_) {
      dener_dds_service_request req{};
      req.service = DENER_DDS_SERVICE_NOTIFY_SETPOINTS_STOP;
      req.remain_valid_ms = 100;  // crazyflie_py's notifySetpointsStop default
      notify_call_ = calls_->start(req, t, kNotifyTimeout);
      high_level_landing_ = true;
    }
  }

  // Whether the landing is over: every pursuer down (and no service call still open), or
  // land_timeout_ passed.
  bool landing_over(double t) {
    bool down = !(calls_ && calls_->busy());
    for (size_t i = 0; i < n_pursuers_; ++i) {
      const int32_t m = sps_[i].mode;
      if (m != DENER_DEPLOY_LANDED && m != DENER_DEPLOY_WAITING && m != DENER_DEPLOY_ESTOP) down = false;
    }
    if (down) {
      log_.line(true, "all pursuers down after %.2f s", t - landing_t_);
      return true;
    }
    if (t - landing_t_ > land_timeout_) {
      log_.line(true, "warning: not every pursuer reported landed %.1f s after the land command; exiting",
                land_timeout_);
      return true;
    }
    return false;
  }

  const DeployOptions& opt_;
  const dener_deploy_config& cfg_;
  dener::Deployment& deploy_;
  dener_dds_node* node_;
  EventLog& log_;
  const size_t n_pursuers_;
  std::vector<DroneRecord> drones_;
  std::vector<dener_deploy_setpoint> sps_;
  std::vector<DistanceSample> distances_;
  std::unique_ptr<ServiceCalls> calls_;  // --use-services, else null
  size_t takeoff_call_ = kNoCall, notify_call_ = kNoCall, land_call_ = kNoCall;
  bool took_off_ = false;            // /all/takeoff answered: the controller took off
  bool high_level_landing_ = false;  // landing by /all/land: its LAND setpoints not streamed
  const double land_timeout_;
  bool estop_ = false, landing_ = false;
  double estop_t_ = -1, landing_t_ = 0, next_report_ = 1.0;
  std::string end_ = "duration";
  int exit_status_ = 0;
};

}  // namespace

int run_deploy(const DeployOptions& opt) {
  const double t0 = dener_dds_clock_monotonic();
  const PoseSource poses = parse_pose_source(opt.poses, opt.mode);  // a usage error before anything loads
  const int32_t clock_source = parse_clock_source(opt.clock, opt.mode);
  const std::string ros_node = resolve_ros_node(opt.ros_node, opt.mode, !opt.security.empty(), "dener_deploy");
  const int32_t services = parse_services(opt.use_services, opt.mode);

  // 1. The policy and the controller.
  const std::string policy_path = resolve_policy_path(opt.policy);
  dener::Policy policy = load_policy(policy_path);
  const dener::WorldConfig world = policy.world_config();
  const dener_world_config& wcfg = world.c();
  const std::vector<std::string> names = fleet_names(opt, wcfg);
  const dener::DeployConfig cfg = make_config(opt, policy, wcfg.arena_half_size);
  dener::Deployment deploy = make_controller(opt, policy, cfg);

  // 2. DDS.
  const int32_t sp_type = dds_enum_value("setpoint_type", opt.setpoint);
  const DdsNodePtr node = make_dds_node(dds_enum_value("mode", opt.mode), DENER_DDS_GROUND, sp_type, dds_domain(opt.domain),
                                        dds_config_uri(opt.dds_config), names, opt.security, poses, clock_source,
                                        ros_node, services);
  EventLog log(opt.log_path, "dener deploy", t0);
  log_start(log, opt, policy_path, cfg, wcfg, node.get());

  // 3. The loop, from takeoff until everyone is down.
  GroundStation station(opt, cfg.c(), names, deploy, node.get(), log);
  station.start();
  const SignalGuard signals;
  const RearmSignal rearm;
  RateClock clock(cfg->rate_hz);
  for (;;) {
    const double now = dener_dds_clock_monotonic();
    if (!station.tick(now, now - t0)) break;
    clock.wait();
  }
  return station.finish();
}

}  // namespace dener_cli
