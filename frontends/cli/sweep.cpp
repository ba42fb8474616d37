// `dener sweep`: a grid of training runs (sweep_spec.hpp) in one directory (sweep_state.hpp),
// run by a local process pool or as one Slurm job array. Every point runs through
// `dener sweep run-one DIR --index K`, which trains its run (resuming it if it has a
// checkpoint) and records what happened, so re-running the sweep, a requeued array task and a
// retry after a failure all do the same: finished points are skipped, the others continue.
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "errors.hpp"
#include "progress_view.hpp"
#include "signals.hpp"
#include "sweep_spec.hpp"
#include "sweep_state.hpp"
#include "text_file.hpp"

extern char** environ;

namespace dener_cli {
namespace {

namespace fs = std::filesystem;

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw RuntimeError("cannot find this program (/proc/self/exe): " + ec.message());
  return p.string();
}

std::string host_name() {
  char buf[256] = {};
  return gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string("?");
}

int cores() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

std::string absolute(const std::string& p) {
  std::error_code ec;
  return fs::absolute(p, ec).lexically_normal().string();
}

struct Counts {
  std::map<PointState, int> n;
  std::string text() const {
    std::string s;
    for (PointState k : {PointState::done, PointState::running, PointState::failed, PointState::interrupted,
                         PointState::pending}) {
      auto it = n.find(k);
      s += (s.empty() ? "" : ", ") + std::to_string(it == n.end() ? 0 : it->second) + " " + point_state_name(k);
    }
    return s;
  }
};

Counts count(const std::string& dir, const SweepSpec& spec) {
  Counts c;
  for (const SweepPoint& p : spec.points) ++c.n[read_point_status(dir, p).state];
  return c;
}

// The points an executor should run: all but the finished ones and those another process runs.
std::vector<const SweepPoint*> points_to_run(const std::string& dir, const SweepSpec& spec) {
  std::vector<const SweepPoint*> out;
  for (const SweepPoint& p : spec.points) {
    const PointState s = read_point_status(dir, p).state;
    if (s != PointState::done && s != PointState::running) out.push_back(&p);
  }
  return out;
}

// "0-3,5,7-9"
std::string index_ranges(const std::vector<const SweepPoint*>& pts) {
  std::string s;
  for (size_t i = 0; i < pts.size();) {
    size_t j = i;
    while (j + 1 < pts.size() && pts[j + 1]->index == pts[j]->index + 1) ++j;
    s += (s.empty() ? "" : ",") + std::to_string(pts[i]->index) +
         (j > i ? "-" + std::to_string(pts[j]->index) : std::string());
    i = j + 1;
  }
  return s;
}

void print_points(const std::string& dir, const SweepSpec& spec) {
  std::printf("%-6s %-12s %-9s %-9s %s\n", "point", "state", "attempts", "wall", "name / folder");
  for (const SweepPoint& p : spec.points) {
    const PointStatus s = read_point_status(dir, p);
    std::printf("%-6lld %-12s %-9lld %-9s %s   %s\n", static_cast<long long>(p.index), point_state_name(s.state),
                static_cast<long long>(s.attempts), s.seconds > 0 ? duration_text(s.seconds).c_str() : "-",
                p.name.c_str(), p.dir.c_str());
    if (s.state == PointState::failed || s.state == PointState::interrupted)
      std::printf("       %s%s log: %s\n", s.message.empty() ? "" : s.message.c_str(), s.message.empty() ? "" : ";",
                  point_log_path(dir, p).c_str());
  }
}

// ---------------------------------------------------------------------------------------------
// Slurm

std::string slurm_script(const SweepOptions& opt, const std::string& dir, const SweepSpec& spec,
                         const std::vector<const SweepPoint*>& todo) {
  const std::string number = fs::path(spec.points.front().dir).filename().string();
  const size_t width = number.find('-') == std::string::npos ? number.size() : number.find('-');
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# dener sweep " << spec.spec_path << " --out " << dir << ": one array task per point\n"
    << "#SBATCH --job-name=dener-" << fs::path(dir).filename().string() << "\n"
    << "#SBATCH --array=" << index_ranges(todo) << (opt.max_parallel > 0 ? "%" + std::to_string(opt.max_parallel) : "")
    << "\n"
    << "#SBATCH --cpus-per-task=" << opt.cpus_per_task << "\n"
    << "#SBATCH --output=" << dir << "/logs/%" << width << "a.log\n"
    << "#SBATCH --open-mode=append\n"
    << "# Preempted or requeued, a task resumes its run from the checkpoint.\n"
    << "#SBATCH --requeue\n";
  if (!opt.partition.empty()) s << "#SBATCH --partition=" << opt.partition << "\n";
  if (!opt.time.empty()) s << "#SBATCH --time=" << opt.time << "\n";
  if (!opt.mem.empty()) s << "#SBATCH --mem=" << opt.mem << "\n";
  for (const std::string& line : opt.sbatch_lines) s << "#SBATCH " << line << "\n";
  s << "exec " << self_exe() << " sweep run-one " << dir << " --index \"$SLURM_ARRAY_TASK_ID\" --threads \"${SLURM_CPUS_PER_TASK:-"
    << opt.cpus_per_task << "}\"\n";
  return s.str();
}

// Runs argv, its standard output into `out` (its standard error to ours, or with quiet to
// /dev/null); its exit status (127: could not start).
int run_capture(const std::vector<std::string>& args, std::string& out, bool quiet = false) {
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) return 127;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, pipe_fd[1], 1);
  if (quiet) posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addclose(&fa, pipe_fd[0]);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(pipe_fd[1]);
  if (rc != 0) {
    close(pipe_fd[0]);
    return 127;
  }
  char buf[4096];
  ssize_t n;
  while ((n = read(pipe_fd[0], buf, sizeof buf)) > 0) out.append(buf, static_cast<size_t>(n));
  close(pipe_fd[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The ids of the Slurm jobs this sweep submitted (slurm/jobs), comma-separated; "" if none.
std::string sweep_job_ids(const std::string& dir) {
  std::ifstream jobs(fs::path(dir) / "slurm" / "jobs");
  std::string list;
  for (std::string line; std::getline(jobs, line);)
    if (!line.empty()) list += (list.empty() ? "" : ",") + line.substr(0, line.find(' '));
  return list;
}

int submit_slurm(const SweepOptions& opt, const std::string& dir, const SweepSpec& spec,
                 const std::vector<const SweepPoint*>& todo) {
  // A job of this sweep still queued or running would run its points again after this one.
  if (const std::string ids = sweep_job_ids(dir); !ids.empty()) {
    std::string queued;
    if (run_capture({"squeue", "-h", "-j", ids, "-o", "%i %T"}, queued, true) == 0 && !queued.empty())
      throw UsageError("a job of this sweep is still in the queue:\n" + queued +
                       "wait for it (dener sweep status " + dir + ") or cancel it (scancel) first");
  }
  const std::string script = slurm_script(opt, dir, spec, todo);
  const fs::path slurm_dir = fs::path(dir) / "slurm";
  std::error_code ec;
  fs::create_directories(slurm_dir, ec);
  std::string stamp = utc_now();
  std::replace(stamp.begin(), stamp.end(), ':', '-');
  const std::string path = (slurm_dir / ("job-" + stamp + ".sh")).string();
  write_text_file(path, script);
  std::vector<std::string> args{"sbatch", "--parsable"};
  if (opt.wait) args.push_back("--wait");
  args.push_back(path);
  std::string out;
  std::printf("dener sweep: submitting %zu point%s as one array job: %s\n", todo.size(), todo.size() == 1 ? "" : "s",
              path.c_str());
  std::fflush(stdout);
  const int rc = run_capture(args, out);
  if (rc == 127) throw RuntimeError("cannot run sbatch (is Slurm installed here?); or use --executor local");
  const std::string job = out.substr(0, out.find_first_of(";\n"));
  if (!job.empty()) {
    std::ofstream(slurm_dir / "jobs", std::ios::app) << job << " " << utc_now() << " " << index_ranges(todo) << "\n";
    std::printf("dener sweep: job %s; watch it with: dener sweep status %s\n", job.c_str(), dir.c_str());
  }
  if (rc != 0 && !opt.wait) throw RuntimeError("sbatch failed (exit status " + std::to_string(rc) + ")");
  if (!opt.wait) return 0;
  const Counts c = count(dir, spec);
  std::printf("dener sweep: the job ended: %s\n", c.text().c_str());
  const bool all_done = c.n.count(PointState::done) && c.n.at(PointState::done) == static_cast<int>(spec.points.size());
  if (!all_done) print_points(dir, spec);
  return all_done ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------
// The local process pool

pid_t spawn_point(const std::string& dir, const SweepPoint& p, int threads) {
  const std::string exe = self_exe(), log = point_log_path(dir, p);
  std::vector<std::string> args{exe, "sweep", "run-one", dir, "--index", std::to_string(p.index), "--threads",
                                std::to_string(threads)};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  // Its own process group: a Ctrl-C at the terminal reaches the sweep alone, which stops each
  // run once (SIGTERM: it checkpoints and exits); a second signal would end a run at once.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) throw RuntimeError("cannot start " + exe + ": " + std::strerror(rc));
  return pid;
}

int run_local(const SweepOptions& opt, const std::string& dir, const SweepSpec& spec,
              const std::vector<const SweepPoint*>& todo) {
  const int jobs = std::max(1, opt.jobs > 0 ? opt.jobs : cores());
  const int threads = std::max(1, cores() / jobs);
  std::printf("dener sweep: %zu of %zu points to run, %d at a time (%d thread%s each); logs in %s/logs\n", todo.size(),
              spec.points.size(), jobs, threads, threads == 1 ? "" : "s", dir.c_str());
  std::fflush(stdout);
  const SignalGuard signals;
  std::map<pid_t, std::pair<const SweepPoint*, std::chrono::steady_clock::time_point>> running;
  size_t next = 0, finished = 0;
  int failed = 0;
  bool stopping = false;
  for (;;) {
    if (g_signal != 0 && !stopping) {
      stopping = true;  // the runs write their checkpoints (dener train on SIGTERM) and stop
      std::fprintf(stderr, "dener sweep: %s: stopping %zu run%s (they keep their checkpoints)\n", signal_name(g_signal),
                   running.size(), running.size() == 1 ? "" : "s");
      for (const auto& r : running) kill(r.first, SIGTERM);
    }
    while (!stopping && next < todo.size() && static_cast<int>(running.size()) < jobs) {
      const SweepPoint* p = todo[next++];
      running[spawn_point(dir, *p, threads)] = {p, std::chrono::steady_clock::now()};
    }
    if (running.empty()) break;  // all run, or stopped with the rest not started
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const SweepPoint& p = *it->second.first;
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second.second).count();
    running.erase(it);
    ++finished;
    const PointStatus s = read_point_status(dir, p);
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && s.state == PointState::done;
    if (!ok && !stopping) ++failed;
    std::printf("dener sweep: [%zu/%zu] point %lld (%s) %s after %s%s%s\n", finished, todo.size(),
                static_cast<long long>(p.index), p.name.c_str(), ok ? "done" : point_state_name(s.state),
                duration_text(secs).c_str(), ok ? "" : "; log: ", ok ? "" : point_log_path(dir, p).c_str());
    std::fflush(stdout);
  }
  const Counts c = count(dir, spec);
  std::printf("dener sweep: %s\n", c.text().c_str());
  if (g_signal != 0) return 128 + g_signal;
  if (failed > 0) {
    std::printf("dener sweep: %d point%s failed (run the same command again to retry them):\n", failed,
                failed == 1 ? "" : "s");
    print_points(dir, spec);
    return 1;
  }
  return 0;
}

}  // namespace

int run_sweep(const SweepOptions& opt) {
  const SweepSpec spec = read_sweep_spec(opt.spec_path);
  const std::string dir = absolute(opt.out_dir);
  if (opt.dry_run) {
    std::printf("dener sweep %s: %zu point%s from %s into %s\n", spec.spec_path.c_str(), spec.points.size(),
                spec.points.size() == 1 ? "" : "s", spec.base.c_str(), dir.c_str());
    std::error_code ec;
    const bool exists = fs::exists(fs::path(dir) / "sweep.json", ec);
    if (exists) write_or_check_manifest(dir, spec);  // only checks
    for (const SweepPoint& p : spec.points) {
      std::string over;
      for (const std::string& o : p.overrides) over += " --set " + o;
      std::printf("  %lld  %-8s %s   (%s)\n     %s\n", static_cast<long long>(p.index),
                  exists ? point_state_name(read_point_status(dir, p).state) : "new", p.name.c_str(), p.dir.c_str(),
                  over.c_str());
    }
    if (opt.executor == "slurm") {
      std::vector<const SweepPoint*> todo;
      if (exists) todo = points_to_run(dir, spec);
      else
        for (const SweepPoint& p : spec.points) todo.push_back(&p);
      if (todo.empty()) std::printf("\nnothing to submit: every point is done or running\n");
      else std::printf("\nthe job script (sbatch):\n%s", slurm_script(opt, dir, spec, todo).c_str());
    }
    return 0;
  }
  write_or_check_manifest(dir, spec);
  const std::vector<const SweepPoint*> todo = points_to_run(dir, spec);
  if (todo.empty()) {
    std::printf("dener sweep: nothing to run in %s: %s\n", dir.c_str(), count(dir, spec).text().c_str());
    return 0;
  }
  return opt.executor == "slurm" ? submit_slurm(opt, dir, spec, todo) : run_local(opt, dir, spec, todo);
}

int run_sweep_one(const SweepRunOneOptions& opt) {
  const std::string dir = absolute(opt.dir);
  const SweepSpec spec = read_manifest(dir);
  if (opt.index < 0 || opt.index >= static_cast<int64_t>(spec.points.size()))
    throw UsageError("--index " + std::to_string(opt.index) + " is not a point of " + dir + " (0 .. " +
                     std::to_string(spec.points.size() - 1) + ")");
  const SweepPoint& p = spec.points[static_cast<size_t>(opt.index)];
  std::optional<PointLock> lock = PointLock::try_acquire(dir, p);
  if (!lock) {
    const PointStatus s = read_point_status(dir, p);
    throw RuntimeError("point " + std::to_string(p.index) + " is being run by another process (" + s.host + " pid " +
                       std::to_string(s.pid) + ")");
  }
  PointStatus s = read_point_status(dir, p);
  const std::string run_dir = point_run_dir(dir, p);
  std::error_code ec;
  if (s.state == PointState::done && fs::exists(fs::path(run_dir) / "policy.safetensors", ec)) {
    std::printf("dener sweep: point %lld (%s) is done\n", static_cast<long long>(p.index), p.name.c_str());
    return 0;
  }
  s.state = PointState::running;
  s.host = host_name();
  s.pid = getpid();
  s.started = utc_now();
  s.finished.clear();
  s.message.clear();
  s.exit_code = 0;
  ++s.attempts;
  const char* array_job = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  const char* job = std::getenv("SLURM_JOB_ID");
  s.slurm_job = array_job && task ? std::string(array_job) + "_" + task : job ? std::string(job) : std::string();
  write_point_status(dir, p, s);

  TrainOptions t;
  t.out_dir = run_dir;
  t.argv = {"dener", "sweep", "run-one", dir, "--index", std::to_string(p.index)};
  if (fs::exists(fs::path(run_dir) / "checkpoint.safetensors", ec) || fs::exists(fs::path(run_dir) / "run.json", ec)) {
    t.resume = true;  // its recorded config, from its checkpoint on
  } else {
    t.config_path = spec.base;
    t.overrides = p.overrides;
    if (opt.threads > 0) t.overrides.push_back("train.n_threads=" + std::to_string(opt.threads));
  }
  std::printf("dener sweep: point %lld (%s), attempt %lld on %s: %s %s\n", static_cast<long long>(p.index),
              p.name.c_str(), static_cast<long long>(s.attempts), s.host.c_str(), t.resume ? "resuming" : "starting",
              run_dir.c_str());
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  auto finish = [&](PointState state, int code, const std::string& message) {
    s.state = state;
    s.exit_code = code;
    s.message = message;
    s.finished = utc_now();
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    s.total_seconds += s.seconds;
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);  // this process trained only this point
    s.cpu_seconds += static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                     1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    write_point_status(dir, p, s);
  };
  int rc = 0;
  try {
    rc = run_train(t);
  } catch (const UsageError& e) {
    finish(PointState::failed, 2, e.what());
    throw;
  } catch (const std::exception& e) {
    finish(PointState::failed, 1, e.what());
    throw;
  }
  if (rc == 0) finish(PointState::done, 0, "");
  else if (rc == 128 + SIGINT || rc == 128 + SIGTERM) finish(PointState::interrupted, rc, "stopped by a signal");
  else finish(PointState::failed, rc, "dener train exited with status " + std::to_string(rc));
  return rc;
}

int run_sweep_status(const SweepStatusOptions& opt) {
  const std::string dir = absolute(opt.dir);
  const SweepSpec spec = read_manifest(dir);
  std::printf("sweep %s (%s): %zu points: %s\n\n", dir.c_str(), spec.spec_path.c_str(), spec.points.size(),
              count(dir, spec).text().c_str());
  print_points(dir, spec);
  // The Slurm jobs of this sweep, as squeue (queued, running) and sacct (ended) see them.
  const std::string list = sweep_job_ids(dir);
  if (list.empty()) return 0;
  std::string out;
  if (run_capture({"squeue", "-h", "-j", list, "-o", "%i %T %M %R"}, out, true) == 0) {
    std::printf("\nsqueue (job, state, time, reason):\n%s", out.empty() ? "  nothing queued or running\n" : out.c_str());
  } else {
    std::printf("\nsqueue is not available here\n");
  }
  out.clear();
  // (sacct fails where accounting is off, as with scripts/slurm-local.sh: nothing to show.)
  if (run_capture({"sacct", "-n", "-X", "-j", list, "-o", "JobID,State,Elapsed,ExitCode"}, out, true) == 0 &&
      !out.empty())
    std::printf("\nsacct (job, state, elapsed, exit code):\n%s", out.c_str());
  return 0;
}

}  // namespace dener_cli
