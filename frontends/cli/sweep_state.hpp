// A sweep directory on disk, shared by every executor and by `dener sweep status`:
//   sweep.json          the manifest: spec, base config, axes, every point's folder and overrides
//   points/NNN-.../     each point's run directory (what `dener train --out` makes)
//   status/NNN.json     what the last attempt at the point did (running, done, failed, ...)
//   status/NNN.lock     held (flock) by the process running the point, so a point never runs
//                       twice at once and a dead run's lock is free
//   logs/NNN.log        the point's output, appended by every attempt
//   slurm/              the job scripts and the ids of submitted jobs (the slurm executor)
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "sweep_spec.hpp"

namespace dener_cli {

// Writes DIR/sweep.json for spec, or checks that the one there describes the same sweep (same
// base config and the same points, in order). Throws UsageError if it does not.
void write_or_check_manifest(const std::string& dir, const SweepSpec& spec);

// The sweep in DIR/sweep.json (spec_path, base, axes, set and points). Throws UsageError if
// there is none or it does not parse.
SweepSpec read_manifest(const std::string& dir);

enum class PointState { pending, running, done, failed, interrupted };
const char* point_state_name(PointState s);

struct PointStatus {
  PointState state = PointState::pending;
  int exit_code = 0;
  std::string host;
  int64_t pid = 0;
  std::string started, finished;  // UTC, ISO 8601
  double seconds = 0.0;           // wall time of the attempt
  double total_seconds = 0.0;     // wall time of every attempt
  double cpu_seconds = 0.0;       // CPU time (user + system) of every attempt
  std::string message;            // why it failed
  std::string slurm_job;          // SLURM_JOB_ID (array: <array job>_<task>), if any
  int64_t attempts = 0;
};

// The point's recorded status; a "running" one whose lock is free (its process died: killed,
// preempted, a node lost) reads as interrupted.
PointStatus read_point_status(const std::string& dir, const SweepPoint& p);
void write_point_status(const std::string& dir, const SweepPoint& p, const PointStatus& s);

std::string point_log_path(const std::string& dir, const SweepPoint& p);
std::string point_run_dir(const std::string& dir, const SweepPoint& p);

// An exclusive lock on the point (flock on status/NNN.lock), released when the object dies or
// the process ends, however it ends.
class PointLock {
 public:
  // nullopt if another process holds it.
  static std::optional<PointLock> try_acquire(const std::string& dir, const SweepPoint& p);
  PointLock(PointLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  PointLock& operator=(PointLock&&) = delete;
  PointLock(const PointLock&) = delete;
  ~PointLock();

 private:
  explicit PointLock(int fd) : fd_(fd) {}
  int fd_;
};

std::string utc_now();

// A JSON file's contents; nullopt if it is missing or not JSON.
std::optional<nlohmann::json> read_json_file(const std::string& path);

}  // namespace dener_cli
