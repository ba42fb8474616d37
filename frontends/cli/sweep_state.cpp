#include "sweep_state.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "errors.hpp"
#include "text_file.hpp"

namespace dener_cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFormat = "dener-sweep";
constexpr int kVersion = 1;

std::string number_of(const SweepPoint& p) {
  const std::string d = fs::path(p.dir).filename().string();
  return d.substr(0, d.find('-'));
}

std::string status_path(const std::string& dir, const SweepPoint& p) {
  return (fs::path(dir) / "status" / (number_of(p) + ".json")).string();
}

void make_dirs(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw RuntimeError("cannot create " + p.string() + ": " + ec.message());
}

json manifest_json(const SweepSpec& spec) {
  json points = json::array();
  for (const SweepPoint& p : spec.points)
    points.push_back({{"index", p.index}, {"name", p.name}, {"dir", p.dir}, {"values", p.values}, {"overrides", p.overrides}});
  json axes = json::array();
  for (size_t a = 0; a < spec.axis_keys.size(); ++a)
    axes.push_back({{"key", spec.axis_keys[a]}, {"values", spec.axis_values[a]}});
  return {{"format", kFormat}, {"version", kVersion}, {"spec", spec.spec_path}, {"base", spec.base},
          {"axes", axes},      {"set", spec.set},     {"points", points}};
}

}  // namespace

std::optional<json> read_json_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) return std::nullopt;
  std::stringstream s;
  s << f.rdbuf();
  try {
    return json::parse(s.str());
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

SweepSpec read_manifest(const std::string& dir) {
  const std::string path = (fs::path(dir) / "sweep.json").string();
  const std::optional<json> j = read_json_file(path);
  if (!j) throw UsageError(path + ": no sweep here (missing or not JSON): make one with dener sweep SPEC --out " + dir);
  try {
    if (j->at("format") != kFormat) throw UsageError(path + ": not a dener sweep manifest");
    if (j->at("version").get<int>() > kVersion)
      throw UsageError(path + ": manifest version " + std::to_string(j->at("version").get<int>()) +
                       " is newer than this dener's (" + std::to_string(kVersion) + ")");
    SweepSpec s;
    s.spec_path = j->at("spec").get<std::string>();
    s.base = j->at("base").get<std::string>();
    for (const json& a : j->at("axes")) {
      s.axis_keys.push_back(a.at("key").get<std::string>());
      s.axis_values.push_back(a.at("values").get<std::vector<std::string>>());
    }
    s.set = j->at("set").get<std::vector<std::string>>();
    for (const json& p : j->at("points")) {
      SweepPoint q;
      q.index = p.at("index").get<int64_t>();
      q.name = p.at("name").get<std::string>();
      q.dir = p.at("dir").get<std::string>();
      q.values = p.at("values").get<std::vector<std::string>>();
      q.overrides = p.at("overrides").get<std::vector<std::string>>();
      // A point's folder stays inside the sweep: points/NNN-...
      if (fs::path(q.dir).parent_path() != "points" || q.dir.find("..") != std::string::npos)
        throw UsageError(path + ": point " + std::to_string(q.index) + " has folder '" + q.dir + "' outside points/");
      s.points.push_back(std::move(q));
    }
    return s;
  } catch (const json::exception& e) {
    throw UsageError(path + ": not a valid sweep manifest: " + e.what());
  }
}

void write_or_check_manifest(const std::string& dir, const SweepSpec& spec) {
  const fs::path path = fs::path(dir) / "sweep.json";
  std::error_code ec;
  if (fs::exists(path, ec)) {
    const SweepSpec old = read_manifest(dir);
    auto differ = [&](const std::string& what) {
      throw UsageError(dir + " holds another sweep (" + what + "; its spec was " + old.spec_path +
                       "): run that spec again, or choose another --out");
    };
    if (old.base != spec.base) differ("base " + old.base);
    if (old.points.size() != spec.points.size())
      differ(std::to_string(old.points.size()) + " points, not " + std::to_string(spec.points.size()));
    for (size_t i = 0; i < spec.points.size(); ++i)
      if (old.points[i].overrides != spec.points[i].overrides || old.points[i].dir != spec.points[i].dir)
        differ("point " + std::to_string(i) + " is " + old.points[i].name + ", not " + spec.points[i].name);
    return;
  }
  make_dirs(dir);
  for (const char* sub : {"points", "status", "logs"}) make_dirs(fs::path(dir) / sub);
  write_text_file(path.string(), manifest_json(spec).dump(2) + "\n");
}

const char* point_state_name(PointState s) {
  switch (s) {
    case PointState::pending: return "pending";
    case PointState::running: return "running";
    case PointState::done: return "done";
    case PointState::failed: return "failed";
    case PointState::interrupted: return "interrupted";
  }
  return "?";
}

std::string point_log_path(const std::string& dir, const SweepPoint& p) {
  return (fs::path(dir) / "logs" / (number_of(p) + ".log")).string();
}

std::string point_run_dir(const std::string& dir, const SweepPoint& p) { return (fs::path(dir) / p.dir).string(); }

PointStatus read_point_status(const std::string& dir, const SweepPoint& p) {
  PointStatus s;
  const std::optional<json> j = read_json_file(status_path(dir, p));
  if (!j) return s;
  const std::string state = j->value("state", "pending");
  for (PointState k : {PointState::pending, PointState::running, PointState::done, PointState::failed,
                       PointState::interrupted})
    if (state == point_state_name(k)) s.state = k;
  s.exit_code = j->value("exit_code", 0);
  s.host = j->value("host", "");
  s.pid = j->value("pid", int64_t{0});
  s.started = j->value("started", "");
  s.finished = j->value("finished", "");
  s.seconds = j->value("seconds", 0.0);
  s.total_seconds = j->value("total_seconds", 0.0);
  s.cpu_seconds = j->value("cpu_seconds", 0.0);
  s.message = j->value("message", "");
  s.slurm_job = j->value("slurm_job", "");
  s.attempts = j->value("attempts", int64_t{0});
  if (s.state == PointState::running && PointLock::try_acquire(dir, p)) {
    s.state = PointState::interrupted;  // the lock is free: its process is gone
    s.message = "the process running it (" + s.host + " pid " + std::to_string(s.pid) + ") ended without a word";
  }
  return s;
}

void write_point_status(const std::string& dir, const SweepPoint& p, const PointStatus& s) {
  const json j = {{"state", point_state_name(s.state)}, {"exit_code", s.exit_code}, {"host", s.host},
                  {"pid", s.pid},         {"started", s.started},  {"finished", s.finished},
                  {"seconds", s.seconds}, {"total_seconds", s.total_seconds}, {"cpu_seconds", s.cpu_seconds},
                  {"message", s.message},  {"slurm_job", s.slurm_job},
                  {"attempts", s.attempts}};
  write_text_file(status_path(dir, p), j.dump(2) + "\n");
}

std::optional<PointLock> PointLock::try_acquire(const std::string& dir, const SweepPoint& p) {
  const std::string path = (fs::path(dir) / "status" / (number_of(p) + ".lock")).string();
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw RuntimeError("cannot open " + path + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return std::nullopt;
  }
  return PointLock(fd);
}

PointLock::~PointLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace dener_cli
