// What `dener deploy` and `dener simproxy` share: RAII over dds.h's node, status checks that
// throw with dener_dds_last_error(), a fixed-rate loop clock that wakes for a signal
// (signals.hpp) and a timestamped log. Both commands use libdener_dds through its C ABI (it has
// no C++ binding) and libdener through dener.hpp.
#pragma once

#include <dener/dds.h>

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "errors.hpp"
#include "signals.hpp"

namespace dener_cli {

// Throws RuntimeError("<what>: <dener_dds_last_error()>") unless status is DENER_OK.
inline void check_dds(dener_status status, const std::string& what) {
  if (status == DENER_OK) return;
  std::string msg = dener_dds_last_error();
  if (msg.empty()) msg = dener_status_name(status);
  throw RuntimeError(what + ": " + msg);
}

struct DdsNodeDeleter {
  void operator()(dener_dds_node* n) const { dener_dds_node_destroy(n); }
};
using DdsNodePtr = std::unique_ptr<dener_dds_node, DdsNodeDeleter>;

// The names of an enum field of dener_dds_options ("mode", "setpoint_type") by value, from
// libdener_dds's reflection: the one list of them (the options' --mode and --setpoint words).
inline std::vector<std::string> dds_enum_names(const std::string& field) {
  int32_t n = 0;
  check_dds(dener_dds_options_field_count(&n), "dener_dds_options_field_count");
  for (int32_t i = 0; i < n; ++i) {
    dener_config_field_info info{};
    info.struct_size = sizeof info;
    check_dds(dener_dds_options_field_info_get(i, &info), "dener_dds_options_field_info_get");
    if (field == info.name) return std::vector<std::string>(info.names, info.names + info.n_names);
  }
  throw RuntimeError("dener_dds_options has no enum field '" + field + "'");
}

// The value of `word` among an enum field's names (CLI11 has checked it is one of them).
inline int32_t dds_enum_value(const std::string& field, const std::string& word) {
  const std::vector<std::string> names = dds_enum_names(field);
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == word) return static_cast<int32_t>(i);
  throw RuntimeError("'" + word + "' is not a " + field + " of dener_dds_options");
}

// The Cyclone configuration for --dds-config FILE: a file:// URI of its absolute path; empty
// (no option): nullptr, Cyclone's own rule (CYCLONEDDS_URI, else its defaults).
inline std::string dds_config_uri(const std::string& path) {
  if (path.empty()) return {};
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw UsageError("--dds-config: '" + path + "' is not a file");
  return "file://" + std::filesystem::absolute(path, ec).string();
}

// --domain, else ROS_DOMAIN_ID (as a ROS 2 node would), else 0.
inline uint32_t dds_domain(int64_t option) {
  if (option >= 0) return static_cast<uint32_t>(option);
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (!env || !*env) return 0;
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  if (*end != '\0' || v < 0 || v > 232) throw UsageError(std::string("ROS_DOMAIN_ID='") + env + "' is not in 0 .. 232");
  return static_cast<uint32_t>(v);
}

// --poses: where the poses come from (deploy) or go (simproxy).
struct PoseSource {
  int32_t source = DENER_DDS_POSES_PER_DRONE;  // dener_dds_pose_source
  std::string topic;                           // mocap: the ROS 2 topic; empty: the library's /poses
};

// --poses per-drone | mocap[:TOPIC]; mocap only with --mode ros2. The topic's syntax is the
// library's to check (make_dds_node reports it as --poses).
inline PoseSource parse_pose_source(const std::string& value, const std::string& mode) {
  PoseSource p;
  if (value == "per-drone") return p;
  if (value != "mocap" && value.rfind("mocap:", 0) != 0)
    throw UsageError("--poses: '" + value + "' is not per-drone or mocap[:TOPIC]");
  p.source = DENER_DDS_POSES_MOCAP;
  if (value.size() > 5) {
    p.topic = value.substr(6);
    if (p.topic.empty()) throw UsageError("--poses mocap: the topic after ':' is empty (mocap alone reads /poses)");
  }
  if (mode != "ros2")
    throw UsageError("--poses " + value + " needs --mode ros2 (motion_capture_tracking's NamedPoseArray is a ROS 2 "
                     "message; --mode is " + mode + ")");
  return p;
}

// --clock system | ros; ros only with --mode ros2 (CLI11 has checked the word).
inline int32_t parse_clock_source(const std::string& value, const std::string& mode) {
  if (value == "system") return DENER_DDS_CLOCK_SYSTEM;
  if (mode != "ros2")
    throw UsageError("--clock " + value + " needs --mode ros2 (/clock is a ROS 2 topic; --mode is " + mode + ")");
  return DENER_DDS_CLOCK_ROS;
}

// --use-services: Crazyswarm2's services (ros2 only).
inline int32_t parse_services(bool use, const std::string& mode) {
  if (!use) return DENER_DDS_SERVICES_NONE;
  if (mode != "ros2")
    throw UsageError("--use-services needs --mode ros2 (Crazyswarm2's takeoff, land and emergency are ROS 2 services; "
                     "--mode is " + mode + ")");
  return DENER_DDS_SERVICES_CRAZYSWARM2;
}

// --ros-node NAME | none: the ROS 2 node name the program shows as in the graph (ros2 mode);
// not given: `fallback` in ros2 mode without --security, else none. With --security it is
// opt-in because enclaves made before the graph entry (dener 0.2's keystore) do not grant
// ros_discovery_info, and a node whose permissions refuse a writer does not start: secured
// setups that worked keep working. The name's syntax is the library's to check (make_dds_node
// reports it as --ros-node). Returns "" for none.
inline std::string resolve_ros_node(const std::string& value, const std::string& mode, bool secured,
                                    const char* fallback) {
  if (value.empty()) return mode == "ros2" && !secured ? fallback : "";
  if (value == "none") return "";
  if (mode != "ros2")
    throw UsageError("--ros-node " + value + " needs --mode ros2 (the ROS 2 graph; --mode is " + mode + ")");
  return value;
}

// security: the enclave folder of --security, or "" (unsecured).
inline DdsNodePtr make_dds_node(int32_t mode, int32_t role, int32_t setpoint_type, uint32_t domain,
                                const std::string& config_uri, const std::vector<std::string>& names,
                                const std::string& security, const PoseSource& poses = {},
                                int32_t clock_source = DENER_DDS_CLOCK_SYSTEM, const std::string& ros_node = "",
                                int32_t services = DENER_DDS_SERVICES_NONE) {
  std::vector<const char*> ptrs;
  for (const std::string& n : names) ptrs.push_back(n.c_str());
  dener_dds_options o;
  check_dds(dener_dds_options_default(&o, sizeof o), "dener_dds_options_default");
  o.mode = mode;
  o.role = role;
  o.setpoint_type = setpoint_type;
  o.domain_id = domain;
  o.config = config_uri.empty() ? nullptr : config_uri.c_str();
  o.drone_names = ptrs.data();
  o.n_drones = static_cast<int32_t>(ptrs.size());
  o.security = security.empty() ? nullptr : security.c_str();
  o.pose_source = poses.source;
  o.mocap_topic = poses.topic.empty() ? nullptr : poses.topic.c_str();
  o.clock_source = clock_source;
  o.ros_node_name = ros_node.empty() ? nullptr : ros_node.c_str();
  o.services = services;
  dener_dds_node* n = nullptr;
  const dener_status st = dener_dds_node_create(&o, &n);
  if (st == DENER_ERR_INVALID_ARGUMENT) {
    // "dener_dds_node_create: <field> ...": the option the field comes from.
    std::string msg = dener_dds_last_error();
    const std::string fn = "dener_dds_node_create: ";
    if (msg.rfind(fn, 0) == 0) msg.erase(0, fn.size());
    if (msg.rfind("security", 0) == 0) throw UsageError("--" + msg);
    if (msg.rfind("mocap_topic", 0) == 0 || msg.rfind("pose_source", 0) == 0) throw UsageError("--poses: " + msg);
    if (msg.rfind("ros_node_name", 0) == 0) throw UsageError("--ros-node: " + msg);
    throw UsageError("drone names: " + msg);
  }
  check_dds(st, "cannot start DDS");
  return DdsNodePtr(n);
}

inline std::string topic_name(const dener_dds_node* node, int32_t topic, int32_t drone) {
  char buf[256];
  check_dds(dener_dds_node_topic_name_get(node, topic, drone, buf, sizeof buf, nullptr), "dener_dds_node_topic_name_get");
  return buf;
}

// ---------------------------------------------------------------------------------------------
// A fixed-rate loop on CLOCK_MONOTONIC (the clock of dener_dds_clock_monotonic): wait() sleeps until
// the next period boundary; a loop that fell more than a period behind starts counting again
// from now instead of rushing through the missed ticks.
class RateClock {
 public:
  explicit RateClock(double hz) : period_ns_(static_cast<int64_t>(std::llround(1e9 / hz))) {
    next_ = now_ns() + period_ns_;
  }
  void wait() {
    const int64_t now = now_ns();
    if (now > next_ + period_ns_) next_ = now;
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(next_ / 1000000000);
    ts.tv_nsec = static_cast<long>(next_ % 1000000000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      if (g_signal != 0) break;  // a signal: let the loop see it now
    }
    next_ += period_ns_;
  }

 private:
  static int64_t now_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
  }
  int64_t period_ns_;
  int64_t next_;
};

// ---------------------------------------------------------------------------------------------
// A log of timestamped lines ("[  12.345] text"; seconds since the command started) to a file
// (--log) and, for lines marked loud, to stderr too.
class EventLog {
 public:
  EventLog(const std::string& path, const char* prog, double t0) : prog_(prog), t0_(t0) {
    if (path.empty()) return;
    f_ = std::fopen(path.c_str(), "w");
    if (!f_) throw RuntimeError("cannot open '" + path + "' for writing: " + std::strerror(errno));
  }
  ~EventLog() {
    if (f_) std::fclose(f_);
  }
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;

  double elapsed() const { return dener_dds_clock_monotonic() - t0_; }

  // printf-style; loud: also on stderr (prefixed with the program's name).
  __attribute__((format(printf, 3, 4))) void line(bool loud, const char* fmt, ...) {
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    const double t = elapsed();
    if (f_) {
      std::fprintf(f_, "[%9.3f] %s\n", t, buf);
      std::fflush(f_);
    }
    if (loud) std::fprintf(stderr, "%s: [%7.2f] %s\n", prog_, t, buf);
  }

 private:
  std::FILE* f_ = nullptr;
  const char* prog_;
  double t0_;
};

// The index of name in names, or -1.
inline int32_t index_of(const std::vector<std::string>& names, const std::string& name) {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int32_t>(i);
  return -1;
}

inline const char* deploy_mode_name(int32_t m) {
  static const char* const names[] = {"WAITING", "TAKEOFF", "CHASE", "HOLD", "LAND", "LANDED", "ESTOP"};
  return m >= 0 && m < DENER_DEPLOY_MODE_COUNT ? names[m] : "?";
}

}  // namespace dener_cli
