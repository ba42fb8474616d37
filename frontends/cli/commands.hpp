// The dener program's subcommands. Each returns the process exit status and throws on failure:
// UsageError (exit 2), dener::Error or RuntimeError (exit 1); see errors.hpp.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace dener_cli {

struct SimOptions {
  std::string config_path;              // empty: the library's defaults
  std::vector<std::string> overrides;   // --set key=value, applied after the file, in order
  int64_t episodes = 3;
  std::optional<uint64_t> seed;         // overrides world.seed; also seeds the random policy
  std::string policy = "chase";         // "chase" | "random"
  std::string json_path;                // empty: no JSON; "-": standard output
};
int run_sim(const SimOptions& opt);

struct TrainOptions {
  std::string config_path;             // empty: the library's defaults (or, with --resume, DIR/config.toml)
  std::vector<std::string> overrides;  // --set key=value, applied after the file, in order
  std::string out_dir;                 // empty: runs/<config stem>-<UTC timestamp>
  bool resume = false;                 // continue the run in out_dir from its checkpoint
  std::optional<int64_t> episodes;     // overrides train.episodes (the run's total)
  std::vector<std::string> argv;       // the command line, for run.json
};
int run_train(const TrainOptions& opt);

// `dener sweep SPEC --out DIR` (sweep.cpp; the spec: sweep_spec.hpp, the folder: sweep_state.hpp).
struct SweepOptions {
  std::string spec_path;
  std::string out_dir;
  std::string executor = "local";        // local | slurm
  int jobs = 0;                          // local: runs at a time; 0: one per core
  bool dry_run = false;                  // list the points (and print the job script), run nothing
  bool wait = false;                     // slurm: sbatch --wait, then report
  std::string partition, time, mem;      // slurm: #SBATCH --partition, --time, --mem when given
  int cpus_per_task = 2;                 // slurm: #SBATCH --cpus-per-task, the run's train.n_threads
  int max_parallel = 0;                  // slurm: --array=...%M; 0: no limit
  std::vector<std::string> sbatch_lines; // slurm: more "#SBATCH <line>"s
};
int run_sweep(const SweepOptions& opt);

struct SweepRunOneOptions {
  std::string dir;
  int64_t index = 0;
  int threads = 0;  // train.n_threads of a new run (0: the config's)
};
int run_sweep_one(const SweepRunOneOptions& opt);

struct SweepStatusOptions {
  std::string dir;
};
int run_sweep_status(const SweepStatusOptions& opt);

// `dener report SWEEP_DIR` (report.cpp).
struct ReportOptions {
  std::string dir;
  std::string out_dir;        // default: the sweep's folder
  int64_t skip_first = 2000;  // training episodes left out of the paper's measure
  int64_t window = 1000;      // episodes of the moving average whose convergence is reported
  std::string compare;        // "" | "paper"
  bool no_figures = false;
};
int run_report(const ReportOptions& opt);

struct EvalOptions {
  std::string path;                 // a run directory, a policy file or a checkpoint
  std::optional<int64_t> episodes;  // default: the run's eval.episodes, else 100
  std::optional<uint64_t> seed;     // default: the run's eval.seed, else 12345
  std::string json_path;            // empty: eval.json next to the policy; "-": standard output
};
int run_eval(const EvalOptions& opt);

struct RenderOptions {
  std::string path;               // a run directory, a policy file or a checkpoint
  std::optional<uint64_t> seed;   // default: the run's eval.seed, else 12345
  std::string out;                // default: <run dir>/render-<what>-seed<S>.png|.mp4
  std::string what;               // "snapshot" | "trajectory" | "video"; default from --out
  int32_t size_px = 800;          // square images
  double fps = 10.0;              // video frames per second
};
int run_render(const RenderOptions& opt);

struct BenchOptions {
  bool quick = false;
};
int run_bench(const BenchOptions& opt);

int run_version();

// `dener keystore init DIR` / `create-enclave DIR ENCLAVE --role ROLE` (keystore.cpp): a DDS
// Security keystore in SROS2's layout, written with OpenSSL.
struct KeystoreOptions {
  std::string action;   // init | create-enclave
  std::string dir;      // the keystore
  std::string enclave;  // create-enclave: "/dener/ground"
  std::string role;     // create-enclave: ground | proxy | observer | any
  int64_t domain = -1;  // the governance's and the grant's domain; -1: ROS_DOMAIN_ID, else 0
};
int run_keystore(const KeystoreOptions& opt);
std::string keystore_roles_help();  // "ground: ...; proxy: ..."

// `dener deploy` (frontends/cli/deploy.cpp) and `dener simproxy` (simproxy.cpp), built with
// libdener_dds only (DENER_BUILD_DDS); their options are defined in dds_commands.cpp.
struct DeployOptions {
  std::string policy;                  // a policy file or a run directory
  std::vector<std::string> pursuers;   // drone names, the policy's pursuer order
  std::vector<std::string> evaders;    // the evader(s)
  double rate = 20.0;                  // Hz
  double z = 0.5;                      // flight altitude, metres
  double scale = 1.0;                  // metres per world unit
  std::vector<double> fence;           // xmin,ymin,zmin,xmax,ymax,zmax; empty: the arena, z 0 .. 1.5
  std::optional<double> max_step, stale_hold, stale_land, takeoff_speed, land_speed;
  std::optional<int32_t> horizon;
  std::optional<double> max_pose_lead, max_pose_speed, max_tracking_error, tracking_timeout, landed_z;
  std::vector<double> obstacles;       // x,y per obstacle, metres; required if the policy has obstacles
  std::string mode = "native";         // native | ros2
  std::string setpoint = "position";   // position | full_state (ros2 topic)
  std::string dds_config;              // Cyclone XML file; empty: CYCLONEDDS_URI / defaults
  int64_t domain = -1;                 // -1: ROS_DOMAIN_ID, else 0
  std::string security;                // DDS Security: the enclave folder; empty: unsecured
  std::string poses = "per-drone";     // per-drone | mocap[:TOPIC] (ros2): where poses come from
  std::string pose_time = "source";    // source | receive: which time a pose is stamped with
  std::string clock = "system";        // system | ros (ros2): the stamps' clock (ros: /clock)
  std::string ros_node;                // ROS 2 node name in the graph; empty: dener_deploy (ros2); none
  bool use_services = false;           // ros2: takeoff, land, emergency through Crazyswarm2's /all/ services
  double duration = 0.0;               // seconds, then land and exit 0; 0: until a signal
  std::string log_path, summary_path;
};
int run_deploy(const DeployOptions& opt);

struct SimproxyOptions {
  std::vector<std::string> drones;     // every simulated drone (pursuers and evaders)
  std::vector<std::string> evaders;    // which of them are evaders (simulated here)
  std::string mode = "native";
  std::string dds_config;
  int64_t domain = -1;
  std::string security;                // DDS Security: the enclave folder; empty: unsecured
  std::string poses = "per-drone";     // per-drone | mocap[:TOPIC] (ros2): how poses are published
  std::string clock = "system";        // system | ros (ros2): ros publishes the simulated time on /clock
  std::string ros_node;                // ROS 2 node name in the graph; empty: dener_simproxy (ros2); none
  bool use_services = false;           // ros2: answer Crazyswarm2's /all/ services (takeoff, land, ...)
  double services_silent_after = -1;   // fault (--use-services): take but neither apply nor answer calls after S s
  double clock_freeze_after = -1;      // fault (--clock ros): the simulation pauses after S seconds ...
  double clock_freeze_for = -1;        // ... for S seconds (-1: for good)
  double rate = 50.0;                  // Hz of the simulation and of the poses
  double duration = 0.0;
  std::string evader_policy;           // an exported policy for the evader, or empty: scripted
  std::string evader_script = "flee";
  double evader_speed = 0.5;           // m/s of the scripted evader
  double evader_z = 0.5;
  double scale = 1.0;                  // metres per world unit of the evader's policy
  double arena = 1.0;                  // half size (m) of the square the evader flees in
  double max_speed = 1.0;              // pursuers, m/s (a Crazyflie-like limit)
  double max_accel = 4.0;              // m/s^2
  double tau = 0.1;                    // s, time constant of the setpoint tracking
  std::vector<double> start;           // x,y per drone; empty: drawn from seed
  uint64_t seed = 1;
  std::vector<double> obstacles;
  std::string stale_drone, nan_drone;
  double stale_after = -1, nan_after = -1, estop_after = -1;
  double stale_for = -1;               // s the stale drone's poses stay away; -1: for good
  double estop_grace = 0.25;           // s: setpoints in flight when the stop went out
  bool verbose = false;                // distances on stderr too
  std::string log_path, summary_path;
};
int run_simproxy(const SimproxyOptions& opt);

// Adds the deploy and simproxy subcommands to app. After app.parse, the returned function runs
// the one chosen and returns its exit status, or nullopt if neither was.
std::function<std::optional<int>()> add_dds_commands(CLI::App& app);

}  // namespace dener_cli
