// One DDS participant with the topics, readers and writers of its role and mode.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "decode.hpp"
#include "dener_native.h"
#include "dener_ros2.h"
#include "endpoints.hpp"
#include "internal.hpp"
#include "options_fields.hpp"
#include "wire.hpp"

namespace dener_dds {

namespace {

char* mutable_str(const std::string& s) { return const_cast<char*>(s.c_str()); }

}  // namespace

Node::Node(const dener_dds_options& opts)
    : mode_(opts.mode),
      role_(opts.role),
      setpoint_type_(opts.setpoint_type),
      domain_id_(opts.domain_id),
      frame_id_(opts.frame_id ? opts.frame_id : "world"),
      pose_source_(opts.pose_source),
      clock_source_(opts.clock_source) {
  acquire_domain(domain_id_, opts.config);
  try {
    Qos q;
    if (opts.ros_node_name) {
      // rmw_cyclonedds's participant user_data: ROS 2 tools read the node's enclave from it.
      const std::string user_data = "enclave=" + ros_enclave(opts.security ? opts.security : "") + ";";
      dds_qset_userdata(q.get(), user_data.data(), user_data.size());
    }
    if (opts.security) {
      security_dir_ = opts.security;
      set_security_properties(q.get(), security_dir_);
      participant_ = dds_create_participant(domain_id_, q.get(), nullptr);
      if (participant_ < 0)
        fail(DENER_ERR_IO, "dds_create_participant with the enclave '" + security_dir_ +
                               "': Cyclone's DDS Security refused it (Cyclone DDS return code " +
                               std::to_string(participant_) + ": " + dds_strretcode(participant_) +
                               "); a certificate not signed by identity_ca.cert.pem, a governance or permissions "
                               "file not signed by permissions_ca.cert.pem, a key that is not the certificate's, an "
                               "expired grant or a domain the governance or grant does not cover; Cyclone's trace "
                               "(CYCLONEDDS_URI with <Tracing>) says which");
    } else {
      participant_ = check_dds(dds_create_participant(domain_id_, q.get(), nullptr), "dds_create_participant");
    }
    const bool ros2 = mode_ == DENER_DDS_ROS2;
    const bool ground = role_ == DENER_DDS_GROUND;
    const bool mocap = pose_source_ == DENER_DDS_POSES_MOCAP;  // ros2 only (validate)
    const std::string mocap_topic = mocap ? mocap_dds_topic(opts.mocap_topic) : std::string();
    drones_.resize(static_cast<size_t>(opts.n_drones));
    for (size_t i = 0; i < drones_.size(); ++i) create_drone(i, opts.drone_names[i], mocap_topic);
    if (mocap) create_mocap(mocap_topic);
    if (clock_source_ == DENER_DDS_CLOCK_ROS) create_clock();  // ros2 only (validate)
    estop_topic_ = ros2 ? "rt/dener/emergency_stop" : "dener/emergency_stop";
    const dds_entity_t estop =
        topic(ros2 ? &std_msgs_msg_dds__Bool__desc : &dener_msg_EmergencyStop_desc, estop_topic_);
    // With security, only the identities whose permissions grant it may publish the
    // emergency stop (dener keystore: the ground station's): a node without the grant has no
    // writer for it, rather than no node at all.
    estop_writer_ = writer(estop, estop_topic_, /*optional=*/!security_dir_.empty());
    estop_reader_ = reader(estop, static_cast<int32_t>(kMaxTake), estop_topic_);
    if (!ros2) {
      status_topic_ = "dener/fleet_status";
      const dds_entity_t status = topic(&dener_msg_FleetStatus_desc, status_topic_);
      if (ground)
        status_writer_ = writer(status, status_topic_);
      else
        status_reader_ = reader(status, 1, status_topic_);
    }
    if (opts.services == DENER_DDS_SERVICES_CRAZYSWARM2) create_services();  // ros2 only (validate)
    if (opts.ros_node_name) publish_graph(opts.ros_node_name);  // ros2 only (validate); last: every endpoint
  } catch (...) {
    if (participant_ > 0) dds_delete(participant_);
    release_domain(domain_id_);
    throw;
  }
}

// Drone i's topics, readers and writers; with mocap poses (mocap_topic not empty) no pose
// endpoint of its own.
void Node::create_drone(size_t i, const char* name, const std::string& mocap_topic) {
  const bool ros2 = mode_ == DENER_DDS_ROS2;
  const bool ground = role_ == DENER_DDS_GROUND;
  const bool mocap = !mocap_topic.empty();
  DroneEndpoints& d = drones_[i];
  d.name = name;
  drone_index_.emplace(d.name, static_cast<int32_t>(i));
  if (ros2) {
    d.setpoint_topic = "rt/" + d.name + "/cmd_position";
    d.full_state_topic = "rt/" + d.name + "/cmd_full_state";
    d.pose_topic = mocap ? mocap_topic : "rt/" + d.name + "/pose";
    if (ground && setpoint_type_ == DENER_DDS_SETPOINT_FULL_STATE) d.setpoint_topic = d.full_state_topic;
  } else {
    d.setpoint_topic = "dener/" + d.name + "/setpoint";
    d.pose_topic = "dener/" + d.name + "/pose";
  }
  const dds_topic_descriptor_t* pose_desc = ros2 ? &geometry_msgs_msg_dds__PoseStamped__desc : &dener_msg_Pose_desc;
  const dds_entity_t pose_topic = mocap ? 0 : topic(pose_desc, d.pose_topic);
  if (ground) {
    const dds_topic_descriptor_t* sp_desc = !ros2 ? &dener_msg_Setpoint_desc
                                            : setpoint_type_ == DENER_DDS_SETPOINT_FULL_STATE
                                                ? &crazyflie_interfaces_msg_dds__FullState__desc
                                                : &crazyflie_interfaces_msg_dds__Position__desc;
    d.setpoint_writer = writer(topic(sp_desc, d.setpoint_topic), d.setpoint_topic);
    if (!mocap) d.pose_reader = reader(pose_topic, static_cast<int32_t>(DENER_DDS_POSE_HISTORY), d.pose_topic);
  } else {
    if (ros2) {
      d.setpoint_reader =
          reader(topic(&crazyflie_interfaces_msg_dds__Position__desc, d.setpoint_topic), 1, d.setpoint_topic);
      d.full_state_reader =
          reader(topic(&crazyflie_interfaces_msg_dds__FullState__desc, d.full_state_topic), 1, d.full_state_topic);
    } else {
      d.setpoint_reader = reader(topic(&dener_msg_Setpoint_desc, d.setpoint_topic), 1, d.setpoint_topic);
    }
    if (!mocap) d.pose_writer = writer(pose_topic, d.pose_topic);
  }
}

// Mocap poses: one topic for every drone's pose. The reader keeps the last
// DENER_DDS_POSE_HISTORY messages and is BEST_EFFORT: motion_capture_tracking's writer is
// RELIABLE or, with its topics.poses.qos.mode "sensor", BEST_EFFORT, which a RELIABLE reader
// would never match.
void Node::create_mocap(const std::string& mocap_topic) {
  const dds_entity_t t = topic(&motion_capture_tracking_interfaces_msg_dds__NamedPoseArray__desc, mocap_topic);
  if (role_ == DENER_DDS_GROUND)
    mocap_reader_ = reader(t, static_cast<int32_t>(DENER_DDS_POSE_HISTORY), mocap_topic, /*best_effort=*/true);
  else
    mocap_writer_ = writer(t, mocap_topic);
}

// Simulated time: /clock, written by a proxy (the simulator), read by a ground station with a
// BEST_EFFORT reader of depth 1 (it matches a simulator's reliable or best-effort publisher, and
// only the latest time matters) whose listener records each sample as it arrives.
void Node::create_clock() {
  clock_topic_ = "rt/clock";
  const dds_entity_t t = topic(&rosgraph_msgs_msg_dds__Clock__desc, clock_topic_);
  if (role_ != DENER_DDS_GROUND) {
    clock_writer_ = writer(t, clock_topic_);
    return;
  }
  Qos q;
  endpoint_qos(q.get(), 1, false, /*best_effort=*/true);
  dds_listener_t* l = dds_create_listener(clock_.get());
  if (!l) throw Error(DENER_ERR_OUT_OF_MEMORY, "dds_create_listener failed");
  dds_lset_data_available(l, [](dds_entity_t r, void* arg) {
    // Cyclone's receive thread: nothing may throw out of here; a failed take is left for the next.
    auto* state = static_cast<ClockState*>(arg);
    const double mono = monotonic_s();
    void* samples[1] = {};
    dds_sample_info_t info;
    while (dds_take(r, samples, &info, 1, 1) == 1) {
      if (info.valid_data) {
        state->set(clock_from_wire(*static_cast<const rosgraph_msgs_msg_dds__Clock_*>(samples[0])), mono);
      }
      dds_return_loan(r, samples, 1);
    }
  });
  clock_reader_ = dds_create_reader(participant_, t, q.get(), l);
  dds_delete_listener(l);
  if (clock_reader_ < 0) refused(clock_reader_, "dds_create_reader", clock_topic_);
}

void Node::publish_clock(int64_t ns) {
  if (!clock_writer_)
    throw Error(DENER_ERR_STATE, clock_source_ != DENER_DDS_CLOCK_ROS ? "the node's clock_source is system, not ros"
                                                                       : "a ground-station node does not publish /clock");
  rosgraph_msgs_msg_dds__Clock_ m{};
  m.clock = ros_time(ns);
  check_dds(dds_write(clock_writer_, &m), "dds_write " + clock_topic_);
  clock_->set(ns, monotonic_s());
}

int64_t Node::now_ns(bool* valid) {
  if (clock_source_ != DENER_DDS_CLOCK_ROS) {
    if (valid) *valid = true;
    return realtime_ns();
  }
  std::lock_guard<std::mutex> lock(clock_->mutex);
  if (valid) *valid = clock_->have;
  return clock_->have ? clock_->ns : 0;
}

double Node::age_base(double mono) {
  if (clock_source_ != DENER_DDS_CLOCK_ROS) return realtime_s();
  std::lock_guard<std::mutex> lock(clock_->mutex);
  if (!clock_->have) return std::numeric_limits<double>::quiet_NaN();
  return ros_seconds(ros_time(clock_->ns)) + (mono - clock_->moved);
}

std::string ros_enclave(const std::string& security_dir) {
  const std::string key = "/enclaves/";
  const size_t at = security_dir.rfind(key);
  if (at == std::string::npos) return "/";
  std::string name = security_dir.substr(at + key.size());
  while (!name.empty() && name.back() == '/') name.pop_back();
  return "/" + name;
}

// ROS 2 graph presence, as rmw_cyclonedds and rmw_dds_common do it: one ParticipantEntitiesInfo
// on ros_discovery_info (RELIABLE, TRANSIENT_LOCAL so that a ROS 2 tool started later gets it,
// KEEP_LAST 1), the participant's GID and one node in "/" with the GIDs (DDS GUIDs) of every
// reader and writer of this node, in the order they were made. The writer of
// ros_discovery_info itself is the participant's, not the node's, as in rmw_cyclonedds.
void Node::publish_graph(const std::string& node_name) {
  using Gid = rmw_dds_common_msg_dds__Gid_;
  const auto gid = [](dds_entity_t e) {
    dds_guid_t guid{};
    check_dds(dds_get_guid(e, &guid), "dds_get_guid");
    Gid g{};
    static_assert(sizeof g.data == sizeof guid.v, "a Gid_ holds a DDS GUID (16 bytes, Iron and later)");
    std::memcpy(g.data, guid.v, sizeof g.data);
    return g;
  };
  std::vector<Gid> readers, writers;
  const auto add = [&](dds_entity_t e, std::vector<Gid>& to) {
    if (e > 0) to.push_back(gid(e));
  };
  for (const DroneEndpoints& d : drones_) {  // creation order: create_drone's
    add(d.setpoint_writer, writers);
    add(d.pose_reader, readers);
    add(d.setpoint_reader, readers);
    add(d.full_state_reader, readers);
    add(d.pose_writer, writers);
  }
  add(mocap_reader_, readers);
  add(mocap_writer_, writers);
  add(clock_reader_, readers);
  add(clock_writer_, writers);
  add(estop_writer_, writers);
  add(estop_reader_, readers);
  for (const ServiceEndpoints& e : services_) {  // a client's or a service's pair, as rmw lists them
    add(e.request_writer, writers);
    add(e.reply_reader, readers);
    add(e.request_reader, readers);
    add(e.reply_writer, writers);
  }

  const std::string topic_name = "ros_discovery_info";
  const dds_entity_t t = topic(&rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc, topic_name);
  Qos q;
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q.get(), 1, xcdr1);
  graph_writer_ = dds_create_writer(participant_, t, q.get(), nullptr);
  if (graph_writer_ < 0) refused(graph_writer_, "dds_create_writer", topic_name);

  rmw_dds_common_msg_dds__NodeEntitiesInfo_ node{};
  std::snprintf(node.node_namespace, sizeof node.node_namespace, "%s", "/");
  std::snprintf(node.node_name, sizeof node.node_name, "%s", node_name.c_str());  // <= 255 (validate)
  node.reader_gid_seq = {static_cast<uint32_t>(readers.size()), static_cast<uint32_t>(readers.size()),
                         readers.data(), false};
  node.writer_gid_seq = {static_cast<uint32_t>(writers.size()), static_cast<uint32_t>(writers.size()),
                         writers.data(), false};
  rmw_dds_common_msg_dds__ParticipantEntitiesInfo_ m{};
  m.gid = gid(participant_);
  m.node_entities_info_seq = {1, 1, &node, false};
  check_dds(dds_write(graph_writer_, &m), "dds_write " + topic_name);
}

Node::~Node() {
  // Deleting the participant deletes every topic, reader and writer it holds.
  if (participant_ > 0) dds_delete(participant_);
  release_domain(domain_id_);
}

dds_entity_t Node::topic(const dds_topic_descriptor_t* desc, const std::string& name) {
  return check_dds(dds_create_topic(participant_, desc, name.c_str(), nullptr, nullptr),
                   "dds_create_topic '" + name + "'");
}

// An endpoint Cyclone refused: with security, because the node's permissions do not grant
// the topic (DENER_ERR_STATE, naming it); else a Cyclone failure (DENER_ERR_IO).
void Node::refused(dds_return_t rc, const char* what, const std::string& name) const {
  if (rc == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
    fail(DENER_ERR_STATE, std::string(what) + " '" + name + "': the permissions of the enclave '" + security_dir_ +
                              "' do not grant it (dener keystore create-enclave --role names what each role may "
                              "publish and subscribe)");
  throw CycloneError(rc, std::string(what) + " '" + name + "'");
}

dds_entity_t Node::writer(dds_entity_t topic, const std::string& name, bool optional) {
  Qos q;
  endpoint_qos(q.get(), 1, true);
  const dds_entity_t w = dds_create_writer(participant_, topic, q.get(), nullptr);
  if (w >= 0) return w;
  if (optional && w == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) return 0;
  refused(w, "dds_create_writer", name);
}

dds_entity_t Node::reader(dds_entity_t topic, int32_t depth, const std::string& name, bool best_effort) {
  Qos q;
  endpoint_qos(q.get(), depth, false, best_effort);
  const dds_entity_t r = dds_create_reader(participant_, topic, q.get(), nullptr);
  if (r < 0) refused(r, "dds_create_reader", name);
  return r;
}

void Node::publish_setpoint(int32_t drone, const dener_dds_setpoint& sp) {
  DroneEndpoints& d = drones_[static_cast<size_t>(drone)];
  if (!d.setpoint_writer) throw Error(DENER_ERR_STATE, "a proxy node does not publish setpoints");
  const int64_t now = sp.stamp > 0 ? seconds_to_ns(sp.stamp) : now_ns();
  ++d.setpoint_seq;
  if (mode_ == DENER_DDS_NATIVE) {
    dener_msg_Setpoint m{};
    m.drone = mutable_str(d.name);
    m.seq = d.setpoint_seq;
    m.stamp_ns = now;
    m.x = sp.x;
    m.y = sp.y;
    m.z = sp.z;
    m.yaw = sp.yaw;
    m.vx = sp.vx;
    m.vy = sp.vy;
    m.vz = sp.vz;
    m.mode = sp.mode;
    check_dds(dds_write(d.setpoint_writer, &m), "dds_write " + d.setpoint_topic);
  } else if (setpoint_type_ == DENER_DDS_SETPOINT_FULL_STATE) {
    crazyflie_interfaces_msg_dds__FullState_ m{};
    m.header.stamp = ros_time(now);
    m.header.frame_id = mutable_str(frame_id_);
    m.pose.position.x = sp.x;
    m.pose.position.y = sp.y;
    m.pose.position.z = sp.z;
    m.pose.orientation = yaw_quaternion(sp.yaw);
    m.twist.linear.x = sp.vx;
    m.twist.linear.y = sp.vy;
    m.twist.linear.z = sp.vz;
    check_dds(dds_write(d.setpoint_writer, &m), "dds_write " + d.setpoint_topic);
  } else {
    crazyflie_interfaces_msg_dds__Position_ m{};
    m.header.stamp = ros_time(now);
    m.header.frame_id = mutable_str(frame_id_);
    m.x = static_cast<float>(sp.x);
    m.y = static_cast<float>(sp.y);
    m.z = static_cast<float>(sp.z);
    m.yaw = static_cast<float>(degrees(sp.yaw));  // crazyflie_interfaces/Position: degrees
    check_dds(dds_write(d.setpoint_writer, &m), "dds_write " + d.setpoint_topic);
  }
}

bool Node::take_setpoint(int32_t drone, dener_dds_setpoint* out) {
  DroneEndpoints& d = drones_[static_cast<size_t>(drone)];
  if (!d.setpoint_reader) throw Error(DENER_ERR_STATE, "a ground-station node does not read setpoints");
  bool have = false;
  dener_dds_setpoint best{};
  auto offer = [&](const dener_dds_setpoint& sp) {
    if (!have || sp.stamp >= best.stamp) best = sp;
    have = true;
  };
  if (mode_ == DENER_DDS_NATIVE) {
    take_all<dener_msg_Setpoint>(d.setpoint_reader, [&](const dener_msg_Setpoint& m, const dds_sample_info_t&) {
      offer(setpoint_from_wire(m));
    });
  } else {
    take_all<crazyflie_interfaces_msg_dds__Position_>(
        d.setpoint_reader, [&](const crazyflie_interfaces_msg_dds__Position_& m, const dds_sample_info_t&) {
          offer(setpoint_from_wire(m));
        });
    take_all<crazyflie_interfaces_msg_dds__FullState_>(
        d.full_state_reader, [&](const crazyflie_interfaces_msg_dds__FullState_& m, const dds_sample_info_t&) {
          offer(setpoint_from_wire(m));
        });
  }
  if (!have) return false;
  best.received = monotonic_s();
  *out = best;
  return true;
}

void Node::publish_pose(int32_t drone, const dener_dds_pose& pose) {
  DroneEndpoints& d = drones_[static_cast<size_t>(drone)];
  if (role_ != DENER_DDS_PROXY) throw Error(DENER_ERR_STATE, "a ground-station node does not publish poses");
  const int64_t stamp = pose.stamp > 0 ? seconds_to_ns(pose.stamp) : now_ns();
  if (mocap_writer_) {  // a frame of this drone alone
    const char* name = d.name.c_str();
    publish_mocap(&name, &pose, 1, stamp);
    return;
  }
  ++d.pose_seq;
  if (mode_ == DENER_DDS_NATIVE) {
    dener_msg_Pose m{};
    m.drone = mutable_str(d.name);
    m.seq = d.pose_seq;
    m.stamp_ns = stamp;
    m.x = pose.x;
    m.y = pose.y;
    m.z = pose.z;
    m.yaw = pose.yaw;
    check_dds(dds_write(d.pose_writer, &m), "dds_write " + d.pose_topic);
  } else {
    geometry_msgs_msg_dds__PoseStamped_ m{};
    m.header.stamp = ros_time(stamp);
    m.header.frame_id = mutable_str(frame_id_);
    m.pose.position.x = pose.x;
    m.pose.position.y = pose.y;
    m.pose.position.z = pose.z;
    m.pose.orientation = yaw_quaternion(pose.yaw);
    check_dds(dds_write(d.pose_writer, &m), "dds_write " + d.pose_topic);
  }
}

void Node::publish_mocap(const char* const* names, const dener_dds_pose* poses, size_t n, int64_t stamp_ns) {
  if (!mocap_writer_)
    throw Error(DENER_ERR_STATE, role_ == DENER_DDS_PROXY ? "the node's pose_source is per_drone, not mocap"
                                                           : "a ground-station node does not publish poses");
  std::vector<motion_capture_tracking_interfaces_msg_dds__NamedPose_> bodies(n);
  for (size_t k = 0; k < n; ++k) {
    bodies[k].name = const_cast<char*>(names[k]);
    bodies[k].pose.position.x = poses[k].x;
    bodies[k].pose.position.y = poses[k].y;
    bodies[k].pose.position.z = poses[k].z;
    bodies[k].pose.orientation = yaw_quaternion(poses[k].yaw);
  }
  motion_capture_tracking_interfaces_msg_dds__NamedPoseArray_ m{};
  m.header.stamp = ros_time(stamp_ns);
  m.header.frame_id = mutable_str(frame_id_);
  m.poses._maximum = static_cast<uint32_t>(n);
  m.poses._length = static_cast<uint32_t>(n);
  m.poses._buffer = bodies.data();
  m.poses._release = false;
  const std::string& topic = drones_.front().pose_topic;
  check_dds(dds_write(mocap_writer_, &m), "dds_write " + topic);
}

bool Node::take_pose(int32_t drone, dener_dds_pose* out) {
  // Every sample is taken (so the next call sees only newer ones); the newest is kept.
  dener_dds_pose batch[DENER_DDS_POSE_HISTORY];
  bool have = false;
  for (size_t n; (n = take_poses(drone, batch, DENER_DDS_POSE_HISTORY)) > 0;) {
    *out = batch[n - 1];
    have = true;
  }
  return have;
}

void Node::drain_mocap() {
  const double received = monotonic_s();
  const double now = age_base(received);
  const auto drone_of = [&](const char* name) -> int32_t {
    const auto it = drone_index_.find(name);
    return it == drone_index_.end() ? -1 : it->second;
  };
  using Frame = motion_capture_tracking_interfaces_msg_dds__NamedPoseArray_;
  take_all<Frame>(mocap_reader_, [&](const Frame& m, const dds_sample_info_t&) {
    mocap_poses(m, drone_of, [&](int32_t i, dener_dds_pose p) {
      p.received = received;
      p.age = now - p.stamp;
      std::deque<dener_dds_pose>& q = drones_[static_cast<size_t>(i)].mocap_poses;
      if (q.size() == DENER_DDS_POSE_HISTORY) q.pop_front();  // KEEP_LAST, per drone
      q.push_back(p);
    });
  });
}

size_t Node::take_poses(int32_t drone, dener_dds_pose* out, size_t cap) {
  DroneEndpoints& d = drones_[static_cast<size_t>(drone)];
  if (role_ != DENER_DDS_GROUND) throw Error(DENER_ERR_STATE, "a proxy node does not read poses");
  if (mocap_reader_) {
    drain_mocap();
    size_t n = 0;
    for (; n < cap && !d.mocap_poses.empty(); ++n) {
      out[n] = d.mocap_poses.front();
      d.mocap_poses.pop_front();
    }
    return n;
  }
  size_t n = 0;
  const double received = monotonic_s();
  const double now = age_base(received);
  auto keep = [&](dener_dds_pose p) {
    p.received = received;
    p.age = now - p.stamp;
    out[n++] = p;
  };
  if (mode_ == DENER_DDS_NATIVE) {
    take_all<dener_msg_Pose>(
        d.pose_reader, [&](const dener_msg_Pose& m, const dds_sample_info_t&) { keep(pose_from_wire(m)); }, cap);
  } else {
    take_all<geometry_msgs_msg_dds__PoseStamped_>(
        d.pose_reader,
        [&](const geometry_msgs_msg_dds__PoseStamped_& m, const dds_sample_info_t&) { keep(pose_from_wire(m)); }, cap);
  }
  return n;
}

void Node::publish_estop(bool engaged, const char* reason) {
  if (!estop_writer_)
    throw Error(DENER_ERR_STATE, "the permissions of the enclave '" + security_dir_ + "' do not grant publishing '" +
                                     estop_topic_ + "' (only the ground station's identity may)");
  ++estop_seq_;
  if (mode_ == DENER_DDS_NATIVE) {
    std::string why = reason ? reason : "";
    dener_msg_EmergencyStop m{};
    m.seq = estop_seq_;
    m.stamp_ns = realtime_ns();
    m.engaged = engaged;
    m.reason = mutable_str(why);
    check_dds(dds_write(estop_writer_, &m), "dds_write " + estop_topic_);
  } else {
    std_msgs_msg_dds__Bool_ m{};
    m.data = engaged;
    check_dds(dds_write(estop_writer_, &m), "dds_write " + estop_topic_);
  }
}

void Node::take_estop(bool* engaged, bool* released) {
  *engaged = false;
  *released = false;
  if (mode_ == DENER_DDS_NATIVE) {
    take_all<dener_msg_EmergencyStop>(estop_reader_, [&](const dener_msg_EmergencyStop& m, const dds_sample_info_t&) {
      (estop_engaged(m) ? *engaged : *released) = true;
    });
  } else {
    take_all<std_msgs_msg_dds__Bool_>(estop_reader_, [&](const std_msgs_msg_dds__Bool_& m, const dds_sample_info_t&) {
      (estop_engaged(m) ? *engaged : *released) = true;
    });
  }
}

void Node::publish_status(bool estop, const int32_t* modes) {
  if (mode_ != DENER_DDS_NATIVE) throw Error(DENER_ERR_STATE, "the fleet status exists in native mode only");
  if (!status_writer_) throw Error(DENER_ERR_STATE, "a proxy node does not publish the fleet status");
  std::vector<dener_msg_DroneStatus> list(drones_.size());
  for (size_t i = 0; i < drones_.size(); ++i) {
    list[i].drone = mutable_str(drones_[i].name);
    list[i].mode = modes[i];
  }
  dener_msg_FleetStatus m{};
  m.seq = ++status_seq_;
  m.stamp_ns = realtime_ns();
  m.estop = estop;
  m.drones._maximum = static_cast<uint32_t>(list.size());
  m.drones._length = static_cast<uint32_t>(list.size());
  m.drones._buffer = list.data();
  m.drones._release = false;
  check_dds(dds_write(status_writer_, &m), "dds_write " + status_topic_);
}

bool Node::take_status(int32_t* estop, int32_t* modes) {
  if (mode_ != DENER_DDS_NATIVE) throw Error(DENER_ERR_STATE, "the fleet status exists in native mode only");
  if (!status_reader_) throw Error(DENER_ERR_STATE, "a ground-station node does not read the fleet status");
  bool have = false;
  take_all<dener_msg_FleetStatus>(status_reader_, [&](const dener_msg_FleetStatus& m, const dds_sample_info_t&) {
    have = true;
    *estop = m.estop ? 1 : 0;
    status_modes(m, drones_.size(), [&](size_t i) -> const std::string& { return drones_[i].name; }, modes);
  });
  return have;
}

void Node::matched(int32_t drone, int32_t* setpoint_peers, int32_t* pose_peers) const {
  const DroneEndpoints& d = drones_[static_cast<size_t>(drone)];
  auto pub = [](dds_entity_t w) {
    dds_publication_matched_status_t s{};
    check_dds(dds_get_publication_matched_status(w, &s), "dds_get_publication_matched_status");
    return static_cast<int32_t>(s.current_count);
  };
  auto sub = [](dds_entity_t r) {
    dds_subscription_matched_status_t s{};
    check_dds(dds_get_subscription_matched_status(r, &s), "dds_get_subscription_matched_status");
    return static_cast<int32_t>(s.current_count);
  };
  int32_t sp = 0, po = 0;
  if (role_ == DENER_DDS_GROUND) {
    sp = pub(d.setpoint_writer);
    po = sub(mocap_reader_ ? mocap_reader_ : d.pose_reader);
  } else {
    sp = sub(d.setpoint_reader) + (d.full_state_reader ? sub(d.full_state_reader) : 0);
    po = pub(mocap_writer_ ? mocap_writer_ : d.pose_writer);
  }
  if (setpoint_peers) *setpoint_peers = sp;
  if (pose_peers) *pose_peers = po;
}

}  // namespace dener_dds
