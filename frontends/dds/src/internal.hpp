// Internals of libdener_dds: its side of the C boundary, the clocks,
// the domain registry and the node. Nothing here is exported (hidden visibility plus the
// version script); only api.cpp's extern "C" functions are.
#pragma once

#include <dds/dds.h>
#include <dener/dds.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "dener/boundary/boundary.hpp"

namespace dener_dds {

// The boundary is dener/boundary/boundary.hpp's: a failure is a boundary::Error with the status
// the C entry point returns; dds adds its own last error and Cyclone's return codes.
using dener::boundary::Error;
using dener::boundary::fail;
using dener::boundary::require_not_null;

struct LastErrorTag {};
using LastError = dener::boundary::LastError<LastErrorTag>;  // dener_dds_last_error()

// A Cyclone DDS call that returned a negative code: what was called, and the code.
class CycloneError : public std::runtime_error {
 public:
  CycloneError(int32_t rc, const std::string& what) : std::runtime_error(what), rc_(rc) {}
  int32_t rc() const noexcept { return rc_; }

 private:
  int32_t rc_;
};

// Throws CycloneError when rc is negative; returns rc.
int32_t check_dds(int32_t rc, const std::string& what);

// guard()'s hook: a CycloneError is DENER_ERR_IO, "<what>: <Cyclone's message> (Cyclone DDS
// return code <rc>)".
struct CycloneErrors {
  dener::boundary::Failure operator()() const;
};

// Runs an entry point's body (see dener::boundary::guard).
template <class F>
dener_status guard(const char* function, F&& body) noexcept {
  return dener::boundary::guard<LastError>(function, std::forward<F>(body), CycloneErrors{});
}

// The first published size of dener_dds_options (the smallest struct_size accepted): 0.2's,
// before `security`.
inline constexpr size_t kOptionsV1Size = offsetof(dener_dds_options, security);

int64_t realtime_ns();
double realtime_s();
double monotonic_s();

// Domains shared by the nodes of this process: the first node of a domain with a config
// creates it (dds_create_domain), the last one to leave deletes it, so a node's destroy never
// pulls the domain from under another node.
void acquire_domain(uint32_t domain_id, const char* config);
void release_domain(uint32_t domain_id);

// DDS Security (security.cpp): the QoS properties of an SROS2 enclave folder, as rmw_cyclonedds
// sets them, and Cyclone's plugins. A missing folder or file is DENER_ERR_INVALID_ARGUMENT.
void set_security_properties(dds_qos_t* qos, const std::string& enclave_dir);

// The Cyclone entities of one drone. 0 is "none".
struct DroneEndpoints {
  std::string name;
  std::string setpoint_topic;   // written (ground) or read (proxy); ros2 proxy: cmd_position
  std::string full_state_topic; // ros2 only
  std::string pose_topic;       // mocap poses: the NamedPoseArray topic of every drone
  dds_entity_t setpoint_writer = 0;   // ground
  dds_entity_t setpoint_reader = 0;   // proxy: native Setpoint or ros2 cmd_position
  dds_entity_t full_state_reader = 0; // proxy, ros2
  dds_entity_t pose_writer = 0;       // proxy, per-drone poses
  dds_entity_t pose_reader = 0;       // ground, per-drone poses
  uint64_t setpoint_seq = 0;
  uint64_t pose_seq = 0;
  // Ground, mocap poses: this drone's bodies taken from the NamedPoseArray reader and not yet
  // handed over, oldest first, at most DENER_DDS_POSE_HISTORY (the oldest go first).
  std::deque<dener_dds_pose> mocap_poses;
};

// The node's simulated time (clock_source ros): the latest /clock and the monotonic time it
// arrived at (for a ground station: stamped in the reader's listener, on Cyclone's receive
// thread, so that how late the node takes it does not count; hence the mutex).
struct ClockState {
  std::mutex mutex;
  bool have = false;
  int64_t ns = 0;     // the latest /clock (published or received)
  double moved = 0;   // monotonic seconds when ns first arrived (or was published)
  void set(int64_t t_ns, double mono) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!have || t_ns != ns) moved = mono;  // the time moved (or jumped back); a repeat does not count
    ns = t_ns;
    have = true;
  }
};

// One ROS 2 service's endpoints (services crazyswarm2). 0 is "none".
struct ServiceEndpoints {
  std::string request_topic, reply_topic;  // rq/<service>Request, rr/<service>Reply
  dds_entity_t request_writer = 0, reply_reader = 0;  // ground: the client
  dds_entity_t request_reader = 0, reply_writer = 0;  // proxy: the server
  // Ground: the client's identity in rmw_cyclonedds's request header, its request writer's
  // instance handle (rmw_send_request's header.guid = pubiid).
  uint64_t client = 0;
  std::deque<int64_t> replied;  // ground: the sequence numbers answered, the last kRepliesKept
};

class Node {
 public:
  explicit Node(const dener_dds_options& opts);  // opts already validated
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  int32_t mode() const { return mode_; }
  int32_t role() const { return role_; }
  int32_t n_drones() const { return static_cast<int32_t>(drones_.size()); }
  const DroneEndpoints& drone(int32_t i) const { return drones_[static_cast<size_t>(i)]; }
  const std::string& estop_topic() const { return estop_topic_; }
  const std::string& status_topic() const { return status_topic_; }

  void publish_setpoint(int32_t drone, const dener_dds_setpoint& sp);
  bool take_setpoint(int32_t drone, dener_dds_setpoint* sp);
  void publish_pose(int32_t drone, const dener_dds_pose& pose);
  // A mocap proxy's frame: n bodies named names[k] at poses[k], the header stamped stamp_ns.
  void publish_mocap(const char* const* names, const dener_dds_pose* poses, size_t n, int64_t stamp_ns);
  bool take_pose(int32_t drone, dener_dds_pose* pose);
  size_t take_poses(int32_t drone, dener_dds_pose* poses, size_t cap);  // oldest first
  void publish_estop(bool engaged, const char* reason);
  void take_estop(bool* engaged, bool* released);
  void publish_status(bool estop, const int32_t* modes);
  bool take_status(int32_t* estop, int32_t* modes);
  void matched(int32_t drone, int32_t* setpoint_peers, int32_t* pose_peers) const;
  // Simulated time (clock_source ros): a proxy publishes /clock; every node's "now".
  void publish_clock(int64_t ns);
  // The node's time in ns (system: realtime; ros: the latest /clock, 0 before any); *valid
  // (may be NULL): false for ros before the first /clock.
  int64_t now_ns(bool* valid = nullptr);
  // ROS 2 services (services.cpp; service already checked to be a dener_dds_service).
  bool has_services() const { return services_[0].request_topic.size() > 0; }
  void require_services() const;  // DENER_ERR_STATE without them
  bool service_ready(int32_t service) const;
  int64_t call_service(const dener_dds_service_request& req);       // ground; returns the seq
  bool service_replied(int32_t service, int64_t seq);               // ground
  bool take_service_request(dener_dds_service_request* req);        // proxy
  void send_service_reply(const dener_dds_service_request& req);    // proxy

 private:
  dds_entity_t topic(const dds_topic_descriptor_t* desc, const std::string& name);
  // name: the topic's, for messages. optional: a writer the permissions refuse is 0, not an error.
  dds_entity_t writer(dds_entity_t topic, const std::string& name, bool optional = false);
  // best_effort: a BEST_EFFORT reader (it matches RELIABLE and BEST_EFFORT writers alike).
  dds_entity_t reader(dds_entity_t topic, int32_t depth, const std::string& name, bool best_effort = false);
  [[noreturn]] void refused(dds_return_t rc, const char* what, const std::string& name) const;
  void create_drone(size_t i, const char* name, const std::string& mocap_topic);  // "": per-drone poses
  void create_mocap(const std::string& mocap_topic);
  // Ground, mocap poses: every NamedPoseArray in the reader into the drones' mocap_poses.
  void drain_mocap();
  void create_clock();
  // ROS 2 graph presence (ros_node_name): the ros_discovery_info writer and its one sample.
  void publish_graph(const std::string& node_name);
  void create_services();  // services crazyswarm2 (services.cpp)
  // What a pose's age is measured against at monotonic time `mono`: realtime seconds, or (clock
  // ros) the latest /clock plus the monotonic time since it last moved; NaN before any /clock.
  double age_base(double mono);

  int32_t mode_;
  int32_t role_;
  int32_t setpoint_type_;
  uint32_t domain_id_;
  std::string frame_id_;
  std::string security_dir_;  // the enclave folder; empty: unsecured
  dds_entity_t participant_ = 0;
  std::vector<DroneEndpoints> drones_;
  std::string estop_topic_, status_topic_;
  dds_entity_t estop_writer_ = 0, estop_reader_ = 0;
  dds_entity_t status_writer_ = 0, status_reader_ = 0;
  int32_t pose_source_;
  dds_entity_t mocap_writer_ = 0, mocap_reader_ = 0;  // mocap poses: proxy / ground
  std::unordered_map<std::string, int32_t> drone_index_;  // name -> index in drones_
  uint64_t estop_seq_ = 0, status_seq_ = 0;
  int32_t clock_source_;
  std::string clock_topic_;                           // clock ros: "rt/clock"
  dds_entity_t clock_writer_ = 0, clock_reader_ = 0;  // clock ros: proxy / ground
  std::unique_ptr<ClockState> clock_ = std::make_unique<ClockState>();  // the listener's argument
  dds_entity_t graph_writer_ = 0;  // ros_node_name: ros_discovery_info
  std::array<ServiceEndpoints, DENER_DDS_SERVICE_COUNT> services_;  // services crazyswarm2
  int64_t service_seq_ = 0;  // ground: the last request's sequence number (rmw's next_request_id)
  // Proxy: requests taken from the readers and not yet handed over, oldest (source stamp) first.
  std::deque<std::pair<int64_t, dener_dds_service_request>> requests_;
};

// The ROS 2 enclave of a participant, as rmw_cyclonedds puts it in the user_data
// ("enclave=<it>;"): "/", or for an SROS2 enclave folder <keystore>/enclaves/<name> "/<name>".
std::string ros_enclave(const std::string& security_dir);

}  // namespace dener_dds
