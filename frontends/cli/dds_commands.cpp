// The command-line options of `dener deploy` and `dener simproxy` (built with libdener_dds).
#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <optional>

#include "errors.hpp"
#include "commands.hpp"
#include "dds_support.hpp"

namespace dener_cli {

namespace {

struct DdsCommandState {
  DeployOptions deploy;
  SimproxyOptions sim;
  CLI::App* deploy_cmd = nullptr;
  CLI::App* sim_cmd = nullptr;
  // Optional numbers of deploy (CLI11 fills plain values; counted options become optionals).
  double max_step = 0, stale_hold = 0, stale_land = 0, takeoff_speed = 0, land_speed = 0;
  int32_t horizon = 0;
  CLI::Option *max_step_opt = nullptr, *stale_hold_opt = nullptr, *stale_land_opt = nullptr,
              *takeoff_opt = nullptr, *land_opt = nullptr, *horizon_opt = nullptr;
  // The pose and tracking checks (issue 15).
  double max_pose_lead = 0, max_pose_speed = 0, max_tracking_error = 0, tracking_timeout = 0, landed_z = 0;
  CLI::Option *max_pose_lead_opt = nullptr, *max_pose_speed_opt = nullptr, *max_tracking_error_opt = nullptr,
              *tracking_timeout_opt = nullptr, *landed_z_opt = nullptr;
};

const auto kPositive = CLI::PositiveNumber;

void add_dds_options(CLI::App* c, std::string& mode, std::string& config, int64_t& domain, std::string& security,
                     std::string& poses, std::string& clock, const char* clock_doc, std::string& ros_node,
                     const char* ros_node_default) {
  c->add_option("--mode", mode, "Wire mode: native (dener's own IDL) or ros2 (rmw_cyclonedds names and types, "
                                "Crazyswarm2) (default native)")
      ->check(CLI::IsMember(dds_enum_names("mode")));
  c->add_option("--dds-config", config,
                "Cyclone DDS configuration file (default: CYCLONEDDS_URI, else Cyclone's defaults); "
                "frontends/dds/config/loopback.xml keeps everything on this machine")
      ->type_name("FILE");
  c->add_option("--domain", domain, "DDS domain id 0 .. 232 (default: ROS_DOMAIN_ID, else 0)")
      ->type_name("ID")
      ->check(CLI::Range(int64_t{0}, int64_t{232}));
  c->add_option("--security", security,
                "DDS Security (authentication, access control, encryption): this program's enclave folder, "
                "from dener keystore create-enclave or ros2 security create_enclave (default: unsecured)")
      ->type_name("DIR");
  c->add_option("--poses", poses,
                "Pose topics: per-drone (one pose topic per drone, default) or mocap[:TOPIC] (--mode ros2: one "
                "motion_capture_tracking NamedPoseArray for every drone, bodies matched by name; TOPIC default /poses)")
      ->type_name("SOURCE");
  c->add_option("--clock", clock, clock_doc)->check(CLI::IsMember({"system", "ros"}));
  c->add_option("--ros-node", ros_node,
                std::string("--mode ros2: the ROS 2 node this program shows as, so that ros2 node list lists it "
                            "(ros_discovery_info, as rmw_cyclonedds publishes it; ROS 2 Iron and later), or none "
                            "(default ") + ros_node_default + "; with --security none, as enclaves from before dener 0.3 "
                            "do not grant ros_discovery_info)")
      ->type_name("NAME");
}

void add_deploy_command(CLI::App& app, DdsCommandState* s) {
  DeployOptions& d = s->deploy;
  CLI::App* dc = app.add_subcommand(
      "deploy", "Fly exported pursuers on drones over Cyclone DDS: poses in, one setpoint per pursuer out");
  s->deploy_cmd = dc;
  dc->footer(
      "Each pursuer's setpoint comes from its own local observation and actor (dener.h's deployment controller), "
      "clamped to the geofence and to --max-step per tick; a drone whose pose is older than --stale-hold is held, "
      "older than --stale-land landed; NaN/Inf, out-of-range, future-stamped (--max-pose-lead) and too fast "
      "(--max-pose-speed) poses are rejected and logged; a pursuer that does not follow its setpoints "
      "(--max-tracking-error, --tracking-timeout) or does not leave the ground is held, then landed; a drone counts "
      "as landed only when its pose says so (--landed-z). An emergency-stop message stops every chase setpoint. "
      "Takeoff and landing are streamed (z ramps). SIGUSR1 takes off again the landed pursuers whose poses are "
      "fresh (after a stale-pose landing, a tracking failure or a released emergency stop). SIGINT/SIGTERM land "
      "every pursuer, then exit 130/143.");
  dc->add_option("--policy", d.policy, "The exported policy (policy.safetensors) or a run directory")
      ->type_name("FILE")
      ->required();
  dc->add_option("--pursuers", d.pursuers, "The pursuers' drone names in the policy's order, e.g. cf1,cf2,cf3")
      ->type_name("NAMES")
      ->delimiter(',')
      ->required();
  dc->add_option("--evader", d.evaders, "The evader's drone name (comma-separated if the policy has several)")
      ->type_name("NAME")
      ->delimiter(',')
      ->required();
  dc->add_option("--rate", d.rate, "Setpoint rate in Hz (default 20; stream at >= 10 Hz)")->check(CLI::Range(1.0, 1000.0));
  dc->add_option("--z", d.z, "Flight altitude in metres (default 0.5)")->type_name("METRES")->check(kPositive);
  dc->add_option("--scale", d.scale, "Metres per unit of the policy's world (default 1)")->check(kPositive);
  dc->add_option("--fence", d.fence,
                 "Geofence in metres: xmin,ymin,zmin,xmax,ymax,zmax (default: the policy's arena, z 0 .. 1.5)")
      ->type_name("BOX")
      ->delimiter(',')
      ->expected(6);
  s->max_step_opt = dc->add_option("--max-step", s->max_step, "Largest setpoint change per tick, metres (default 0.1)")
                        ->check(kPositive);
  s->stale_hold_opt =
      dc->add_option("--stale-hold", s->stale_hold, "Hold a drone whose pose is older than this, seconds (default 0.3)")
          ->check(kPositive);
  s->stale_land_opt =
      dc->add_option("--stale-land", s->stale_land, "Land a drone whose pose is older than this, seconds (default 1.5)")
          ->check(kPositive);
  s->takeoff_opt = dc->add_option("--takeoff-speed", s->takeoff_speed, "z ramp up, m/s (default 0.3)")->check(kPositive);
  s->land_opt = dc->add_option("--land-speed", s->land_speed, "z ramp down, m/s (default 0.3)")->check(kPositive);
  s->horizon_opt =
      dc->add_option("--horizon", s->horizon, "World steps the setpoint looks ahead, 1 .. 1000 (default 1)")
          ->check(CLI::Range(1, 1000));
  s->max_pose_lead_opt =
      dc->add_option("--max-pose-lead", s->max_pose_lead,
                     "Drop poses stamped more than this after the tick's clock, seconds (default 0.05)")
          ->check(CLI::NonNegativeNumber);
  s->max_pose_speed_opt =
      dc->add_option("--max-pose-speed", s->max_pose_speed,
                     "Reject poses implying a faster move from the drone's previous pose, m/s (default 5)")
          ->check(kPositive);
  s->max_tracking_error_opt =
      dc->add_option("--max-tracking-error", s->max_tracking_error,
                     "A pursuer farther than this from its setpoint for longer than --tracking-timeout holds, "
                     "then lands, metres (default 0.3)")
          ->check(kPositive);
  s->tracking_timeout_opt =
      dc->add_option("--tracking-timeout", s->tracking_timeout,
                     "That time; also the slack after the takeoff ramp by which a pursuer must be off the "
                     "ground, seconds (default 1)")
          ->check(kPositive);
  s->landed_z_opt = dc->add_option("--landed-z", s->landed_z,
                                   "A pose at most this above the fence's floor is on the ground, metres (default 0.1)")
                        ->check(kPositive);
  dc->add_option("--obstacles", d.obstacles,
                 "Obstacle positions in metres: x1,y1,x2,y2,... (required if the policy's world has obstacles)")
      ->type_name("XY")
      ->delimiter(',');
  add_dds_options(dc, d.mode, d.dds_config, d.domain, d.security, d.poses, d.clock,
                  "Clock of the stamps and of the poses' ages: system (default) or ros (--mode ros2: the simulated "
                  "time of /clock, from Crazyswarm2's sim backend or simproxy --clock ros; a clock that stops "
                  "ages every pose, so the pursuers hold, then land)",
                  d.ros_node, "dener_deploy");
  dc->add_option("--setpoint", d.setpoint,
                 "ros2 setpoint topic: position (cmd_position, Crazyswarm2's hardware backends) or full_state "
                 "(cmd_full_state, its sim backend) (default position)")
      ->check(CLI::IsMember(dds_enum_names("setpoint_type")));
  dc->add_flag("--use-services", d.use_services,
              "--mode ros2: take off through Crazyswarm2's /all/takeoff service, land through "
              "/all/notify_setpoints_stop then /all/land, and call /all/emergency when the emergency stop engages, "
              "instead of streaming the takeoff and landing (a takeoff without a reply within 2 s: no takeoff; a "
              "landing call without one (0.25 s for notify_setpoints_stop, 2 s for land): the streamed landing)");
  dc->add_option("--pose-time", d.pose_time,
                 "Time a pose counts from: source (the sender's stamp; clocks must agree) or receive (default source)")
      ->check(CLI::IsMember({"source", "receive"}));
  dc->add_option("--duration", d.duration, "Fly this many seconds, then land and exit 0 (default: until SIGINT/SIGTERM)")
      ->type_name("S")
      ->check(CLI::NonNegativeNumber);
  dc->add_option("--log", d.log_path, "Write a timestamped event log")->type_name("FILE");
  dc->add_option("--summary", d.summary_path, "Write a JSON summary on exit")->type_name("FILE");
}

void add_simproxy_command(CLI::App& app, DdsCommandState* s) {
  SimproxyOptions& p = s->sim;
  CLI::App* sc = app.add_subcommand(
      "simproxy", "A simulated radio proxy and fleet: takes setpoints over DDS, flies simulated drones, publishes poses");
  s->sim_cmd = sc;
  sc->footer(
      "Pursuers track their setpoints (first order, --tau) within --max-speed and --max-accel; without setpoints "
      "for 0.5 s they hover and after 2 s their motors stop, as a Crazyflie's commander watchdog does. The evader "
      "flees or acts with --evader-policy. Faults for tests: --stale-drone/--stale-after, --nan-drone/--nan-after, "
      "--estop-after. SIGINT/SIGTERM exit 130/143 after writing --summary.");
  sc->add_option("--drones", p.drones, "Every simulated drone, e.g. cf1,cf2,cf3,cf4 (evaders last for a policy)")
      ->type_name("NAMES")
      ->delimiter(',')
      ->required();
  sc->add_option("--evader", p.evaders, "Which drone(s) the evader is")->type_name("NAME")->delimiter(',')->required();
  add_dds_options(sc, p.mode, p.dds_config, p.domain, p.security, p.poses, p.clock,
                  "Clock of the stamps: system (default) or ros (--mode ros2: publish the simulated time on /clock "
                  "and stamp the poses with it)",
                  p.ros_node, "dener_simproxy");
  sc->add_flag("--use-services", p.use_services,
              "--mode ros2: answer Crazyswarm2's /all/takeoff, /all/land, /all/notify_setpoints_stop and "
              "/all/emergency services as its server would, flying the simulated drones accordingly");
  sc->add_option("--rate", p.rate, "Simulation and pose rate in Hz (default 50)")->check(CLI::Range(1.0, 1000.0));
  sc->add_option("--duration", p.duration, "Run this many seconds, then exit 0 (default: until SIGINT/SIGTERM)")
      ->type_name("S")
      ->check(CLI::NonNegativeNumber);
  auto* pol = sc->add_option("--evader-policy", p.evader_policy, "Drive the evader with this exported policy")
                  ->type_name("FILE");
  sc->add_option("--evader-script", p.evader_script, "Scripted evader: flee (default)")
      ->check(CLI::IsMember({"flee"}))
      ->excludes(pol);
  sc->add_option("--evader-speed", p.evader_speed, "Speed of the scripted evader, m/s (default 0.5)")->check(kPositive);
  sc->add_option("--evader-z", p.evader_z, "The evader's altitude, metres (default 0.5)")->check(CLI::NonNegativeNumber);
  sc->add_option("--scale", p.scale, "Metres per unit of the evader policy's world (default 1)")->check(kPositive);
  sc->add_option("--arena", p.arena, "Half size of the square the evader flees in and starts are drawn from, m (default 1)")
      ->check(kPositive);
  sc->add_option("--max-speed", p.max_speed, "Pursuers' speed limit, m/s (default 1)")->check(kPositive);
  sc->add_option("--max-accel", p.max_accel, "Acceleration limit, m/s^2 (default 4)")->check(kPositive);
  sc->add_option("--tau", p.tau, "Time constant of the setpoint tracking, s (default 0.1)")->check(kPositive);
  sc->add_option("--start", p.start, "Start positions x1,y1,x2,y2,... in metres (default: drawn from --seed)")
      ->type_name("XY")
      ->delimiter(',');
  sc->add_option("--seed", p.seed, "Seed of the drawn start positions (default 1)");
  sc->add_option("--obstacles", p.obstacles, "Obstacle positions x1,y1,... in metres (for the evader's policy)")
      ->type_name("XY")
      ->delimiter(',');
  sc->add_option("--stale-drone", p.stale_drone, "Fault: stop publishing this drone's pose ...")->type_name("NAME");
  sc->add_option("--stale-after", p.stale_after, "... after S seconds")->type_name("S")->check(CLI::NonNegativeNumber);
  sc->add_option("--stale-for", p.stale_for, "... for S seconds, then publish it again (default: for good)")
      ->type_name("S")
      ->check(kPositive);
  sc->add_option("--nan-drone", p.nan_drone, "Fault: publish NaN poses of this drone ...")->type_name("NAME");
  sc->add_option("--nan-after", p.nan_after, "... after S seconds")->type_name("S")->check(CLI::NonNegativeNumber);
  sc->add_option("--clock-freeze-after", p.clock_freeze_after,
                 "Fault (--clock ros): pause the simulation after S seconds: nothing moves, /clock and the poses' "
                 "stamps stop ...")
      ->type_name("S")
      ->check(CLI::NonNegativeNumber);
  sc->add_option("--clock-freeze-for", p.clock_freeze_for, "... for S seconds, then run on (default: for good)")
      ->type_name("S")
      ->check(kPositive);
  sc->add_option("--services-silent-after", p.services_silent_after,
                 "Fault (--use-services): after S seconds take the service calls but neither apply nor answer them")
      ->type_name("S")
      ->check(CLI::NonNegativeNumber);
  sc->add_option("--estop-after", p.estop_after, "Fault: publish an emergency stop after S seconds")
      ->type_name("S")
      ->check(CLI::NonNegativeNumber);
  sc->add_flag("--verbose", p.verbose, "Print the per-second distances on stderr too");
  sc->add_option("--log", p.log_path, "Write a timestamped event log (with the per-second distances)")->type_name("FILE");
  sc->add_option("--summary", p.summary_path, "Write a JSON summary on exit")->type_name("FILE");
}

// deploy's options with the optional numbers given on the command line.
DeployOptions deploy_options(const DdsCommandState& s) {
  DeployOptions o = s.deploy;
  if (s.max_step_opt->count()) o.max_step = s.max_step;
  if (s.stale_hold_opt->count()) o.stale_hold = s.stale_hold;
  if (s.stale_land_opt->count()) o.stale_land = s.stale_land;
  if (s.takeoff_opt->count()) o.takeoff_speed = s.takeoff_speed;
  if (s.land_opt->count()) o.land_speed = s.land_speed;
  if (s.horizon_opt->count()) o.horizon = s.horizon;
  if (s.max_pose_lead_opt->count()) o.max_pose_lead = s.max_pose_lead;
  if (s.max_pose_speed_opt->count()) o.max_pose_speed = s.max_pose_speed;
  if (s.max_tracking_error_opt->count()) o.max_tracking_error = s.max_tracking_error;
  if (s.tracking_timeout_opt->count()) o.tracking_timeout = s.tracking_timeout;
  if (s.landed_z_opt->count()) o.landed_z = s.landed_z;
  return o;
}

// Runs the subcommand that was given, if it is one of these two.
std::optional<int> run_dds_command(const DdsCommandState& s) {
  if (*s.deploy_cmd) return run_deploy(deploy_options(s));
  if (*s.sim_cmd) {
    const SimproxyOptions& o = s.sim;
    if (o.stale_drone.empty() != (o.stale_after < 0)) throw UsageError("--stale-drone and --stale-after go together");
    if (o.stale_for > 0 && o.stale_after < 0) throw UsageError("--stale-for needs --stale-drone and --stale-after");
    if (o.nan_drone.empty() != (o.nan_after < 0)) throw UsageError("--nan-drone and --nan-after go together");
    if (o.services_silent_after >= 0 && !o.use_services)
      throw UsageError("--services-silent-after needs --use-services");
    if (o.clock_freeze_after >= 0 && o.clock != "ros") throw UsageError("--clock-freeze-after needs --clock ros");
    if (o.clock_freeze_for > 0 && o.clock_freeze_after < 0)
      throw UsageError("--clock-freeze-for needs --clock-freeze-after");
    return run_simproxy(o);
  }
  return std::nullopt;
}

}  // namespace

std::function<std::optional<int>()> add_dds_commands(CLI::App& app) {
  auto s = std::make_shared<DdsCommandState>();
  add_deploy_command(app, s.get());
  add_simproxy_command(app, s.get());
  return [s]() -> std::optional<int> { return run_dds_command(*s); };
}

}  // namespace dener_cli
