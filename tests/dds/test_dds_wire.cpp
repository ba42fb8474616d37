// The bytes libdener_dds puts on the wire, against the CDR layout worked out here by hand.
//
// A node publishes a sample with known values; a plain Cyclone reader in the same process (its
// own participant, on the same domain) takes it as serialized data (dds_takecdr) and the test
// compares the bytes with what the XCDR1 rules give:
//   encapsulation header 00 01 00 00 (CDR, little-endian; options 0),
//   then the fields in declaration order, each aligned to its own size (1, 2, 4 or 8) counted
//   from the first byte after the header, little-endian; a string is a uint32 length that
//   counts the terminating NUL, the characters, the NUL.
// XCDR2 would align 8-byte fields to 4 only (and use header 00 07 for a final type), so the
// doubles after the 18-byte header of PoseStamped_ tell the two apart.
// It also checks the writers' QoS as discovery publishes it (DCPSPublication): RELIABLE,
// VOLATILE, data representation XCDR1 only. For motion_capture_tracking's NamedPoseArray_ the
// other way too: bytes written out here as rmw_cyclonedds would send them go out through a
// plain Cyclone writer (dds_writecdr), and a ground node must read them as the poses they hold.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsrt/iovec.h>
#include <dener/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "test_domain.h"

#include "dener_native.h"
#include "dener_ros2.h"

namespace {

// 100 .. 199 (the loop tests' drivers take 1 .. 99).
uint32_t test_domain() { return dener_test_domain(100, 199); }

std::string loopback_config() { return std::string("file://") + DENER_DDS_LOOPBACK_XML; }

// The expected serialization, written field by field from the rules above.
class Cdr {
 public:
  Cdr() : bytes_{0x00, 0x01, 0x00, 0x00} {}
  Cdr& i32(int32_t v) { return put(&v, 4); }
  Cdr& u32(uint32_t v) { return put(&v, 4); }
  Cdr& u64(uint64_t v) { return put(&v, 8); }
  Cdr& i64(int64_t v) { return put(&v, 8); }
  Cdr& f32(float v) { return put(&v, 4); }
  Cdr& f64(double v) { return put(&v, 8); }
  Cdr& boolean(bool v) {
    bytes_.push_back(v ? 1 : 0);
    return *this;
  }
  // Bytes as they are (uint8 arrays: no alignment).
  Cdr& raw(const std::vector<uint8_t>& b) {
    bytes_.insert(bytes_.end(), b.begin(), b.end());
    return *this;
  }
  Cdr& str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
    return *this;
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  // Little-endian on this (x86-64 / little-endian) machine: the bytes of the value as stored.
  Cdr& put(const void* v, size_t size) {
    while ((bytes_.size() - 4) % size != 0) bytes_.push_back(0);
    const auto* p = static_cast<const uint8_t*>(v);
    bytes_.insert(bytes_.end(), p, p + size);
    return *this;
  }
  std::vector<uint8_t> bytes_;
};

std::string hex(const std::vector<uint8_t>& b) {
  std::string s;
  char buf[4];
  for (size_t i = 0; i < b.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%02x", b[i]);
    s += (i % 4 == 0 && i ? " | " : i ? " " : "") + std::string(buf);
  }
  return s;
}

// A raw Cyclone participant, topic and reader for one topic.
class RawReader {
 public:
  // transient_local: a TRANSIENT_LOCAL reader, which also gets what a TRANSIENT_LOCAL writer
  // wrote before the two matched.
  RawReader(const dds_topic_descriptor_t* desc, const std::string& topic, bool transient_local = false) {
    participant_ = dds_create_participant(test_domain(), nullptr, nullptr);
    EXPECT_GT(participant_, 0) << dds_strretcode(participant_);
    topic_ = dds_create_topic(participant_, desc, topic.c_str(), nullptr, nullptr);
    EXPECT_GT(topic_, 0) << dds_strretcode(topic_);
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    if (transient_local) dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    const dds_data_representation_id_t both[] = {DDS_DATA_REPRESENTATION_XCDR1, DDS_DATA_REPRESENTATION_XCDR2};
    dds_qset_data_representation(q, 2, both);
    reader_ = dds_create_reader(participant_, topic_, q, nullptr);
    dds_delete_qos(q);
    EXPECT_GT(reader_, 0) << dds_strretcode(reader_);
  }
  ~RawReader() { dds_delete(participant_); }
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;

  bool wait_matched() const {
    for (int i = 0; i < 500; ++i) {
      dds_subscription_matched_status_t st{};
      if (dds_get_subscription_matched_status(reader_, &st) == 0 && st.current_count > 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  // The serialized bytes of the next sample (header included); empty after 5 s without one.
  // *type (if not NULL) receives the sample's sertype: the topic's, for write_bytes.
  // *writer (if not NULL) receives the sample's publication_handle: Cyclone's instance handle of
  // the writer that sent it.
  std::vector<uint8_t> take_bytes(const ddsi_sertype** type = nullptr, dds_instance_handle_t* writer = nullptr) const {
    for (int i = 0; i < 500; ++i) {
      struct ddsi_serdata* sd = nullptr;
      dds_sample_info_t info;
      const dds_return_t n = dds_takecdr(reader_, &sd, 1, &info, DDS_ANY_STATE);
      if (n == 1) {
        std::vector<uint8_t> out;
        if (info.valid_data) {
          out.resize(ddsi_serdata_size(sd));
          ddsi_serdata_to_ser(sd, 0, out.size(), out.data());
          if (type) *type = sd->type;  // the topic holds it as long as this participant lives
          if (writer) *writer = info.publication_handle;
        }
        ddsi_serdata_unref(sd);
        if (!out.empty()) return out;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return {};
  }

  // A plain writer of this participant on the topic: XCDR1, VOLATILE, KEEP_LAST 1, RELIABLE or
  // BEST_EFFORT (motion_capture_tracking's two QoS modes for /poses: "none" and "sensor").
  dds_entity_t writer(bool best_effort) const {
    dds_qos_t* q = dds_create_qos();
    if (best_effort)
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    else
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
    dds_qset_data_representation(q, 1, xcdr1);
    const dds_entity_t w = dds_create_writer(participant_, topic_, q, nullptr);
    dds_delete_qos(q);
    EXPECT_GT(w, 0) << dds_strretcode(w);
    return w;
  }

  // Sends `bytes` (encapsulation header included) as they are from writer w. type: the topic's
  // sertype (from take_bytes). False if Cyclone refused the bytes (they do not decode as the
  // type) or the write.
  static bool write_bytes(dds_entity_t w, const ddsi_sertype* type, std::vector<uint8_t> bytes) {
    ddsrt_iovec_t iov{};
    iov.iov_base = bytes.data();
    iov.iov_len = static_cast<decltype(iov.iov_len)>(bytes.size());
    ddsi_serdata* sd = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, bytes.size());
    if (!sd) return false;
    return dds_writecdr(w, sd) == 0;  // consumes sd
  }

  // What discovery says of the other participants: each one's user_data, and the GUIDs of its
  // writers and readers by topic name, read from DCPSParticipant / DCPSPublication /
  // DCPSSubscription until `want` endpoints of other participants have appeared (or 5 s).
  struct Peer {
    std::string user_data;
    bool has_user_data = false;
    std::vector<std::pair<std::string, std::vector<uint8_t>>> writers, readers;
  };
  // Keyed by the participant's GUID, its 16 bytes as a string.
  std::map<std::string, Peer> peers(size_t want) const {
    const auto bytes = [](const dds_guid_t& g) { return std::string(g.v, g.v + sizeof g.v); };
    dds_guid_t self{};
    dds_get_guid(participant_, &self);
    std::map<std::string, Peer> out;
    for (int i = 0; i < 500; ++i) {
      out.clear();
      size_t endpoints = 0;
      for (const dds_entity_t builtin : {DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, DDS_BUILTIN_TOPIC_DCPSPUBLICATION,
                                         DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION}) {
        const dds_entity_t r = dds_create_reader(participant_, builtin, nullptr, nullptr);
        void* samples[64] = {};
        dds_sample_info_t infos[64];
        const dds_return_t n = dds_read(r, samples, infos, 64, 64);
        for (dds_return_t k = 0; k < n; ++k) {
          if (!infos[k].valid_data) continue;
          if (builtin == DDS_BUILTIN_TOPIC_DCPSPARTICIPANT) {
            const auto* p = static_cast<const dds_builtintopic_participant_t*>(samples[k]);
            if (bytes(p->key) == bytes(self)) continue;
            Peer& peer = out[bytes(p->key)];
            void* ud = nullptr;
            size_t sz = 0;
            if (dds_qget_userdata(p->qos, &ud, &sz) && sz > 0) {
              peer.has_user_data = true;
              peer.user_data.assign(static_cast<const char*>(ud), sz);
            }
            dds_free(ud);
          } else {
            const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[k]);
            if (bytes(ep->participant_key) == bytes(self)) continue;
            auto& list = builtin == DDS_BUILTIN_TOPIC_DCPSPUBLICATION ? out[bytes(ep->participant_key)].writers
                                                                     : out[bytes(ep->participant_key)].readers;
            list.emplace_back(ep->topic_name ? ep->topic_name : "", std::vector<uint8_t>(ep->key.v, ep->key.v + 16));
            ++endpoints;
          }
        }
        if (n > 0) dds_return_loan(r, samples, n);
        dds_delete(r);
      }
      if (endpoints >= want) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return out;
  }

  // The QoS of the (first) remote or local writer on this reader's topic, from discovery.
  dds_qos_t* writer_qos(const std::string& topic) const {
    const dds_entity_t r = dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
    dds_qos_t* found = nullptr;
    for (int i = 0; i < 300 && !found; ++i) {
      void* samples[16] = {};
      dds_sample_info_t infos[16];
      const dds_return_t n = dds_read(r, samples, infos, 16, 16);
      for (dds_return_t k = 0; k < n; ++k) {
        const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[k]);
        if (!found && infos[k].valid_data && ep->topic_name && topic == ep->topic_name) {
          found = dds_create_qos();
          dds_copy_qos(found, ep->qos);
        }
      }
      if (n > 0) dds_return_loan(r, samples, n);
      if (!found) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    dds_delete(r);
    return found;
  }

 private:
  dds_entity_t participant_ = 0, topic_ = 0, reader_ = 0;
};

struct NodeDeleter {
  void operator()(dener_dds_node* n) const { dener_dds_node_destroy(n); }
};
using NodePtr = std::unique_ptr<dener_dds_node, NodeDeleter>;

NodePtr make_node(int32_t mode, int32_t role, int32_t setpoint_type = DENER_DDS_SETPOINT_POSITION,
                  int32_t pose_source = DENER_DDS_POSES_PER_DRONE, int32_t clock_source = DENER_DDS_CLOCK_SYSTEM,
                  int32_t services = DENER_DDS_SERVICES_NONE) {
  static const char* const names[] = {"cf1", "cf2"};
  static const std::string config = loopback_config();
  dener_dds_options o;
  EXPECT_EQ(dener_dds_options_default(&o, sizeof o), DENER_OK);
  o.mode = mode;
  o.role = role;
  o.setpoint_type = setpoint_type;
  o.pose_source = pose_source;
  o.clock_source = clock_source;
  o.services = services;
  o.domain_id = test_domain();
  o.config = config.c_str();
  o.drone_names = names;
  o.n_drones = 2;
  dener_dds_node* n = nullptr;
  EXPECT_EQ(dener_dds_node_create(&o, &n), DENER_OK) << dener_dds_last_error();
  return NodePtr(n);
}

// A stamp whose fraction is exact in binary: 1700000000 s + 0.1328125 s = 132812500 ns.
constexpr double kStamp = 1700000000.1328125;
constexpr int32_t kSec = 1700000000;
constexpr uint32_t kNanosec = 132812500;

void expect_writer_qos(dds_qos_t* q) {
  ASSERT_NE(q, nullptr) << "the writer did not appear in DCPSPublication";
  dds_reliability_kind_t rel{};
  dds_duration_t blocking = 0;
  ASSERT_TRUE(dds_qget_reliability(q, &rel, &blocking));
  EXPECT_EQ(rel, DDS_RELIABILITY_RELIABLE);
  dds_durability_kind_t dur{};
  ASSERT_TRUE(dds_qget_durability(q, &dur));
  EXPECT_EQ(dur, DDS_DURABILITY_VOLATILE);
  uint32_t n = 0;
  dds_data_representation_id_t* ids = nullptr;
  ASSERT_TRUE(dds_qget_data_representation(q, &n, &ids));
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(ids[0], DDS_DATA_REPRESENTATION_XCDR1);
  dds_free(ids);
  dds_delete_qos(q);
}

TEST(DdsWire, TypeNamesAreRmwCycloneddsNames) {
  EXPECT_STREQ(crazyflie_interfaces_msg_dds__Position__desc.m_typename, "crazyflie_interfaces::msg::dds_::Position_");
  EXPECT_STREQ(crazyflie_interfaces_msg_dds__FullState__desc.m_typename, "crazyflie_interfaces::msg::dds_::FullState_");
  EXPECT_STREQ(geometry_msgs_msg_dds__PoseStamped__desc.m_typename, "geometry_msgs::msg::dds_::PoseStamped_");
  EXPECT_STREQ(std_msgs_msg_dds__Bool__desc.m_typename, "std_msgs::msg::dds_::Bool_");
  EXPECT_STREQ(motion_capture_tracking_interfaces_msg_dds__NamedPoseArray__desc.m_typename,
               "motion_capture_tracking_interfaces::msg::dds_::NamedPoseArray_");
  EXPECT_EQ(motion_capture_tracking_interfaces_msg_dds__NamedPoseArray__desc.m_nkeys, 0u);
  EXPECT_STREQ(rosgraph_msgs_msg_dds__Clock__desc.m_typename, "rosgraph_msgs::msg::dds_::Clock_");
  EXPECT_EQ(rosgraph_msgs_msg_dds__Clock__desc.m_nkeys, 0u);
  // Keyless: no key fields at all.
  EXPECT_EQ(crazyflie_interfaces_msg_dds__Position__desc.m_nkeys, 0u);
  EXPECT_EQ(crazyflie_interfaces_msg_dds__FullState__desc.m_nkeys, 0u);
  EXPECT_EQ(geometry_msgs_msg_dds__PoseStamped__desc.m_nkeys, 0u);
  EXPECT_EQ(dener_msg_Setpoint_desc.m_nkeys, 0u);
  EXPECT_EQ(dener_msg_Pose_desc.m_nkeys, 0u);
  // Services: rmw_cyclonedds's pkg::srv::dds_::Name_Request_ / Name_Response_
  // (ServiceTypeSupport_impl.hpp).
  EXPECT_STREQ(crazyflie_interfaces_srv_dds__Takeoff_Request__desc.m_typename,
               "crazyflie_interfaces::srv::dds_::Takeoff_Request_");
  EXPECT_STREQ(crazyflie_interfaces_srv_dds__Takeoff_Response__desc.m_typename,
               "crazyflie_interfaces::srv::dds_::Takeoff_Response_");
  EXPECT_STREQ(crazyflie_interfaces_srv_dds__Land_Request__desc.m_typename, "crazyflie_interfaces::srv::dds_::Land_Request_");
  EXPECT_STREQ(crazyflie_interfaces_srv_dds__Land_Response__desc.m_typename,
               "crazyflie_interfaces::srv::dds_::Land_Response_");
  EXPECT_STREQ(crazyflie_interfaces_srv_dds__NotifySetpointsStop_Request__desc.m_typename,
               "crazyflie_interfaces::srv::dds_::NotifySetpointsStop_Request_");
  EXPECT_STREQ(crazyflie_interfaces_srv_dds__NotifySetpointsStop_Response__desc.m_typename,
               "crazyflie_interfaces::srv::dds_::NotifySetpointsStop_Response_");
  EXPECT_STREQ(std_srvs_srv_dds__Empty_Request__desc.m_typename, "std_srvs::srv::dds_::Empty_Request_");
  EXPECT_STREQ(std_srvs_srv_dds__Empty_Response__desc.m_typename, "std_srvs::srv::dds_::Empty_Response_");
  EXPECT_EQ(crazyflie_interfaces_srv_dds__Takeoff_Request__desc.m_nkeys, 0u);
  EXPECT_EQ(std_srvs_srv_dds__Empty_Request__desc.m_nkeys, 0u);
}

TEST(DdsWire, PositionBytes) {
  NodePtr ground = make_node(DENER_DDS_ROS2, DENER_DDS_GROUND);
  ASSERT_TRUE(ground);
  RawReader raw(&crazyflie_interfaces_msg_dds__Position__desc, "rt/cf2/cmd_position");
  ASSERT_TRUE(raw.wait_matched());

  dener_dds_setpoint sp{};
  sp.x = 1.5;
  sp.y = -2.25;
  sp.z = 0.75;
  sp.yaw = M_PI / 2;  // sent as 90 degrees
  sp.stamp = kStamp;
  ASSERT_EQ(dener_dds_setpoint_publish(ground.get(), 1, &sp), DENER_OK) << dener_dds_last_error();
  const std::vector<uint8_t> got = raw.take_bytes();

  // Written out once in full (40 bytes), then again with the encoder.
  const std::vector<uint8_t> literal = {
      0x00, 0x01, 0x00, 0x00,                          // CDR_LE, options 0
      0x00, 0xf1, 0x53, 0x65,                          // stamp.sec 1700000000 = 0x6553f100
      0xd4, 0x8e, 0xea, 0x07,                          // stamp.nanosec 132812500 = 0x07ea8ed4
      0x06, 0x00, 0x00, 0x00,                          // frame_id length 6 ("world" + NUL)
      'w',  'o',  'r',  'l',  'd',  0x00, 0x00, 0x00,  // "world", NUL, 2 bytes of padding
      0x00, 0x00, 0xc0, 0x3f,                          // x 1.5f
      0x00, 0x00, 0x10, 0xc0,                          // y -2.25f
      0x00, 0x00, 0x40, 0x3f,                          // z 0.75f
      0x00, 0x00, 0xb4, 0x42,                          // yaw 90.0f (degrees)
  };
  const std::vector<uint8_t> encoded =
      Cdr().i32(kSec).u32(kNanosec).str("world").f32(1.5f).f32(-2.25f).f32(0.75f).f32(90.0f).bytes();
  EXPECT_EQ(literal, encoded) << "the test's own encoder disagrees with the literal";
  EXPECT_EQ(got, literal) << "got      " << hex(got) << "\nexpected " << hex(literal);
  expect_writer_qos(raw.writer_qos("rt/cf2/cmd_position"));
}

TEST(DdsWire, FullStateBytes) {
  NodePtr ground = make_node(DENER_DDS_ROS2, DENER_DDS_GROUND, DENER_DDS_SETPOINT_FULL_STATE);
  ASSERT_TRUE(ground);
  RawReader raw(&crazyflie_interfaces_msg_dds__FullState__desc, "rt/cf1/cmd_full_state");
  ASSERT_TRUE(raw.wait_matched());
  dener_dds_setpoint sp{};
  sp.x = 0.25;
  sp.y = 0.5;
  sp.z = 1.0;
  sp.yaw = 0.0;  // quaternion (0, 0, 0, 1)
  sp.vx = -0.125;
  sp.vy = 0.375;
  sp.vz = 0.0;
  sp.stamp = kStamp;
  ASSERT_EQ(dener_dds_setpoint_publish(ground.get(), 0, &sp), DENER_OK) << dener_dds_last_error();
  const std::vector<uint8_t> got = raw.take_bytes();
  const std::vector<uint8_t> expected = Cdr()
                                            .i32(kSec)
                                            .u32(kNanosec)
                                            .str("world")
                                            .f64(0.25).f64(0.5).f64(1.0)       // pose.position
                                            .f64(0).f64(0).f64(0).f64(1)       // pose.orientation
                                            .f64(-0.125).f64(0.375).f64(0)     // twist.linear
                                            .f64(0).f64(0).f64(0)              // twist.angular
                                            .f64(0).f64(0).f64(0)              // acc
                                            .bytes();
  ASSERT_EQ(expected.size(), 4u + 24u + 16u * 8u);  // the first double at payload offset 24
  EXPECT_EQ(got, expected) << "got      " << hex(got) << "\nexpected " << hex(expected);
  expect_writer_qos(raw.writer_qos("rt/cf1/cmd_full_state"));
}

TEST(DdsWire, PoseStampedBytes) {
  NodePtr proxy = make_node(DENER_DDS_ROS2, DENER_DDS_PROXY);
  ASSERT_TRUE(proxy);
  RawReader raw(&geometry_msgs_msg_dds__PoseStamped__desc, "rt/cf1/pose");
  ASSERT_TRUE(raw.wait_matched());
  dener_dds_pose p{};
  p.x = -1.0;
  p.y = 2.0;
  p.z = 0.5;
  p.yaw = 0.0;
  p.stamp = kStamp;
  ASSERT_EQ(dener_dds_pose_publish(proxy.get(), 0, &p), DENER_OK) << dener_dds_last_error();
  const std::vector<uint8_t> got = raw.take_bytes();
  const std::vector<uint8_t> expected =
      Cdr().i32(kSec).u32(kNanosec).str("world").f64(-1.0).f64(2.0).f64(0.5).f64(0).f64(0).f64(0).f64(1).bytes();
  // 18 bytes of header, 6 of padding, 7 doubles: XCDR1's 8-byte alignment (XCDR2 pads 2).
  ASSERT_EQ(expected.size(), 4u + 24u + 56u);
  EXPECT_EQ(got, expected) << "got      " << hex(got) << "\nexpected " << hex(expected);
  expect_writer_qos(raw.writer_qos("rt/cf1/pose"));
}

TEST(DdsWire, NativeSetpointBytes) {
  NodePtr ground = make_node(DENER_DDS_NATIVE, DENER_DDS_GROUND);
  ASSERT_TRUE(ground);
  RawReader raw(&dener_msg_Setpoint_desc, "dener/cf2/setpoint");
  ASSERT_TRUE(raw.wait_matched());
  dener_dds_setpoint sp{};
  sp.x = 1.0;
  sp.y = 2.0;
  sp.z = 0.5;
  sp.yaw = 0.25;
  sp.vx = 0.125;
  sp.vy = -0.5;
  sp.vz = 0.0;
  sp.mode = DENER_DEPLOY_CHASE;
  sp.stamp = kStamp;
  ASSERT_EQ(dener_dds_setpoint_publish(ground.get(), 1, &sp), DENER_OK) << dener_dds_last_error();
  const std::vector<uint8_t> got = raw.take_bytes();
  const int64_t stamp_ns = int64_t{kSec} * 1000000000 + kNanosec;
  const std::vector<uint8_t> expected = Cdr()
                                            .str("cf2")
                                            .u64(1)  // the first setpoint of cf2
                                            .i64(stamp_ns)
                                            .f64(1.0).f64(2.0).f64(0.5).f64(0.25)
                                            .f64(0.125).f64(-0.5).f64(0.0)
                                            .i32(DENER_DEPLOY_CHASE)
                                            .bytes();
  EXPECT_EQ(got, expected) << "got      " << hex(got) << "\nexpected " << hex(expected);
  expect_writer_qos(raw.writer_qos("dener/cf2/setpoint"));
}

// motion_capture_tracking_interfaces/msg/NamedPoseArray (std_msgs/Header header, NamedPose[]
// poses; NamedPose: string name, geometry_msgs/Pose pose) as rmw_cyclonedds serialises it:
// the header, the sequence's uint32 count (aligned to 4), then each body: its name (a string:
// uint32 length with the NUL, aligned to 4), its 7 doubles (each aligned to 8 from the first
// byte after the encapsulation header). The names' lengths make the padding before the doubles
// differ: "cf1" (4 bytes with the NUL) needs none, "cf10" (5) needs 7 bytes.
TEST(DdsWire, NamedPoseArrayBytes) {
  NodePtr proxy = make_node(DENER_DDS_ROS2, DENER_DDS_PROXY, DENER_DDS_SETPOINT_POSITION, DENER_DDS_POSES_MOCAP);
  ASSERT_TRUE(proxy);
  RawReader raw(&motion_capture_tracking_interfaces_msg_dds__NamedPoseArray__desc, "rt/poses");
  ASSERT_TRUE(raw.wait_matched());
  // Bodies need not be the node's drones: a motion-capture system reports all it tracks.
  const char* const names[] = {"cf1", "cf10"};
  dener_dds_pose poses[2] = {};
  poses[0].x = -1.0;
  poses[0].y = 2.0;
  poses[0].z = 0.5;
  poses[1].x = 0.25;
  poses[1].y = -0.5;
  poses[1].z = 1.0;  // yaw 0: quaternion (0, 0, 0, 1)
  ASSERT_EQ(dener_dds_mocap_publish(proxy.get(), names, poses, 2, kStamp), DENER_OK) << dener_dds_last_error();
  const ddsi_sertype* type = nullptr;
  const std::vector<uint8_t> got = raw.take_bytes(&type);

  const std::vector<uint8_t> literal = {
      0x00, 0x01, 0x00, 0x00,                          // CDR_LE, options 0
      0x00, 0xf1, 0x53, 0x65,                          //  0: header.stamp.sec 1700000000
      0xd4, 0x8e, 0xea, 0x07,                          //  4: header.stamp.nanosec 132812500
      0x06, 0x00, 0x00, 0x00,                          //  8: frame_id length 6
      'w',  'o',  'r',  'l',  'd',  0x00, 0x00, 0x00,  // 12: "world", NUL; 2 bytes of padding
      0x02, 0x00, 0x00, 0x00,                          // 20: poses: 2 bodies
      0x04, 0x00, 0x00, 0x00,                          // 24: poses[0].name length 4
      'c',  'f',  '1',  0x00,                          // 28: "cf1", NUL (32: 8-aligned)
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0xbf,  // 32: position.x -1.0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40,  // 40: position.y 2.0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xe0, 0x3f,  // 48: position.z 0.5
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 56: orientation.x 0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 64: orientation.y 0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 72: orientation.z 0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // 80: orientation.w 1.0
      0x05, 0x00, 0x00, 0x00,                          // 88: poses[1].name length 5
      'c',  'f',  '1',  '0',  0x00,                    // 92: "cf10", NUL
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,        // 97: 7 bytes of padding to 104
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xd0, 0x3f,  // 104: position.x 0.25
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xe0, 0xbf,  // 112: position.y -0.5
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // 120: position.z 1.0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 128: orientation.x 0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 136: orientation.y 0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 144: orientation.z 0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // 152: orientation.w 1.0 (160 bytes)
  };
  const std::vector<uint8_t> encoded = Cdr()
                                           .i32(kSec).u32(kNanosec).str("world")
                                           .u32(2)
                                           .str("cf1").f64(-1.0).f64(2.0).f64(0.5).f64(0).f64(0).f64(0).f64(1)
                                           .str("cf10").f64(0.25).f64(-0.5).f64(1.0).f64(0).f64(0).f64(0).f64(1)
                                           .bytes();
  ASSERT_EQ(literal.size(), 4u + 160u);
  EXPECT_EQ(literal, encoded) << "the test's own encoder disagrees with the literal";
  EXPECT_EQ(got, literal) << "got      " << hex(got) << "\nexpected " << hex(literal);
  expect_writer_qos(raw.writer_qos("rt/poses"));
  ASSERT_NE(type, nullptr);

  // The other way: frames as rmw_cyclonedds sends them (frame_id "" this time: a string of the
  // NUL alone), three bodies, one unknown, cf2 turned by half a turn about z (quaternion
  // (0, 0, 1, 0): yaw pi), into a ground node of the mocap pose source, from a BEST_EFFORT
  // writer (motion_capture_tracking's "sensor" QoS mode) and from a RELIABLE one (its default).
  NodePtr ground = make_node(DENER_DDS_ROS2, DENER_DDS_GROUND, DENER_DDS_SETPOINT_POSITION, DENER_DDS_POSES_MOCAP);
  ASSERT_TRUE(ground);
  const auto frame = [](double cf2_x) {
    return Cdr()
        .i32(kSec + 1).u32(500000000).str("")
        .u32(3)
        .str("cf9").f64(9).f64(9).f64(9).f64(0).f64(0).f64(0).f64(1)
        .str("cf2").f64(cf2_x).f64(-0.25).f64(0.125).f64(0).f64(0).f64(1).f64(0)
        .str("cf1").f64(1.5).f64(0).f64(0.75).f64(0).f64(0).f64(0).f64(1)
        .bytes();
  };
  // Payload offsets: stamp 0, frame_id "" 8 (length 1, the NUL), 3 bytes of padding, the count
  // 16; cf9's name 20, 4 bytes of padding, its doubles 32; cf2 88 (doubles 96); cf1 152 (160).
  ASSERT_EQ(frame(0.5).size(), 4u + 216u);
  const dds_entity_t best_effort = raw.writer(true), reliable = raw.writer(false);
  // The node's reader matches the proxy's writer and both of these.
  int32_t peers = 0;
  for (int i = 0; i < 500 && peers < 3; ++i) {
    ASSERT_EQ(dener_dds_node_matched_get(ground.get(), 0, nullptr, &peers), DENER_OK);
    if (peers < 3) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(peers, 3) << "the ground node's NamedPoseArray reader did not match a RELIABLE and a BEST_EFFORT writer";
  for (const auto& [w, cf2_x] : {std::pair<dds_entity_t, double>{best_effort, 0.5}, {reliable, -0.75}}) {
    ASSERT_TRUE(RawReader::write_bytes(w, type, frame(cf2_x))) << "Cyclone refused the frame";
    dener_dds_pose cf1{}, cf2{};
    int32_t fresh1 = 0, fresh2 = 0;
    for (int i = 0; i < 500 && !(fresh1 && fresh2); ++i) {
      int32_t f = 0;
      ASSERT_EQ(dener_dds_pose_take(ground.get(), 0, &cf1, &f), DENER_OK) << dener_dds_last_error();
      fresh1 |= f;
      ASSERT_EQ(dener_dds_pose_take(ground.get(), 1, &cf2, &f), DENER_OK) << dener_dds_last_error();
      fresh2 |= f;
      if (!(fresh1 && fresh2)) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_TRUE(fresh1 && fresh2) << "the ground node did not take cf1's and cf2's poses from the frame";
    EXPECT_EQ(cf1.x, 1.5);
    EXPECT_EQ(cf1.y, 0.0);
    EXPECT_EQ(cf1.z, 0.75);
    EXPECT_EQ(cf1.yaw, 0.0);
    EXPECT_EQ(cf1.stamp, kSec + 1.5);
    EXPECT_EQ(cf2.x, cf2_x);
    EXPECT_EQ(cf2.y, -0.25);
    EXPECT_EQ(cf2.z, 0.125);
    EXPECT_NEAR(cf2.yaw, M_PI, 1e-12);
    EXPECT_EQ(cf2.stamp, kSec + 1.5);
  }
}

// rosgraph_msgs/msg/Clock (builtin_interfaces/Time clock: int32 sec, uint32 nanosec) on
// rt/clock, as rmw_cyclonedds serialises it: the header, then two 4-byte fields, 8 bytes in
// all. A proxy of clock_source ros publishes it; its own stamps then come from it.
TEST(DdsWire, ClockBytes) {
  NodePtr proxy = make_node(DENER_DDS_ROS2, DENER_DDS_PROXY, DENER_DDS_SETPOINT_POSITION, DENER_DDS_POSES_PER_DRONE,
                            DENER_DDS_CLOCK_ROS);
  ASSERT_TRUE(proxy);
  RawReader raw(&rosgraph_msgs_msg_dds__Clock__desc, "rt/clock");
  ASSERT_TRUE(raw.wait_matched());
  double now = -1;
  int32_t valid = 1;
  ASSERT_EQ(dener_dds_node_clock_get(proxy.get(), &now, &valid), DENER_OK);
  EXPECT_EQ(valid, 0) << "a proxy has no time before it publishes one";
  EXPECT_EQ(now, 0.0);
  ASSERT_EQ(dener_dds_clock_publish(proxy.get(), kStamp), DENER_OK) << dener_dds_last_error();
  const std::vector<uint8_t> got = raw.take_bytes();
  const std::vector<uint8_t> literal = {
      0x00, 0x01, 0x00, 0x00,  // CDR_LE, options 0
      0x00, 0xf1, 0x53, 0x65,  // 0: clock.sec 1700000000 (0x6553f100)
      0xd4, 0x8e, 0xea, 0x07,  // 4: clock.nanosec 132812500 (0x07ea8ed4)
  };
  EXPECT_EQ(literal, Cdr().i32(kSec).u32(kNanosec).bytes()) << "the test's own encoder disagrees with the literal";
  EXPECT_EQ(got, literal) << "got      " << hex(got) << "\nexpected " << hex(literal);
  expect_writer_qos(raw.writer_qos("rt/clock"));
  ASSERT_EQ(dener_dds_node_clock_get(proxy.get(), &now, &valid), DENER_OK);
  EXPECT_EQ(valid, 1);
  EXPECT_EQ(now, kStamp);
  EXPECT_EQ(dener_dds_clock_publish(proxy.get(), -1.0), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(dener_dds_clock_publish(proxy.get(), 2147483648.0), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(dener_dds_clock_publish(proxy.get(), NAN), DENER_ERR_INVALID_ARGUMENT);

  // Stamps of "now" (stamp 0) are the published time: a pose goes out stamped kStamp.
  RawReader poses(&geometry_msgs_msg_dds__PoseStamped__desc, "rt/cf1/pose");
  ASSERT_TRUE(poses.wait_matched());
  dener_dds_pose p{};
  ASSERT_EQ(dener_dds_pose_publish(proxy.get(), 0, &p), DENER_OK) << dener_dds_last_error();
  const std::vector<uint8_t> pose = poses.take_bytes();
  ASSERT_GE(pose.size(), 12u);
  EXPECT_EQ(std::vector<uint8_t>(pose.begin(), pose.begin() + 12), literal) << hex(pose);

  // Nodes of the system clock, and ground stations, publish no /clock.
  NodePtr system = make_node(DENER_DDS_ROS2, DENER_DDS_PROXY);
  NodePtr ground = make_node(DENER_DDS_ROS2, DENER_DDS_GROUND, DENER_DDS_SETPOINT_POSITION, DENER_DDS_POSES_PER_DRONE,
                             DENER_DDS_CLOCK_ROS);
  ASSERT_TRUE(system && ground);
  EXPECT_EQ(dener_dds_clock_publish(system.get(), 1.0), DENER_ERR_STATE);
  EXPECT_NE(std::string(dener_dds_last_error()).find("clock_source"), std::string::npos) << dener_dds_last_error();
  EXPECT_EQ(dener_dds_clock_publish(ground.get(), 1.0), DENER_ERR_STATE);
  EXPECT_EQ(dener_dds_clock_publish(nullptr, 1.0), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(dener_dds_node_clock_get(nullptr, &now, &valid), DENER_ERR_NULL_POINTER);
  ASSERT_EQ(dener_dds_node_clock_get(system.get(), &now, nullptr), DENER_OK);
  EXPECT_NEAR(now, dener_dds_clock_realtime(), 5.0);
}

// The other way: /clock samples written out here as a simulator on rmw_cyclonedds sends them,
// from a plain BEST_EFFORT writer (rclcpp's clock QoS), into a ground node of clock_source ros:
// its time follows them, and a pose's age is the simulated age plus the time since /clock last
// moved, so that a frozen clock makes poses grow old and an advancing one keeps them fresh.
TEST(DdsWire, ClockDrivesAges) {
  NodePtr ground = make_node(DENER_DDS_ROS2, DENER_DDS_GROUND, DENER_DDS_SETPOINT_POSITION, DENER_DDS_POSES_PER_DRONE,
                             DENER_DDS_CLOCK_ROS);
  NodePtr proxy = make_node(DENER_DDS_ROS2, DENER_DDS_PROXY);  // poses with explicit stamps
  ASSERT_TRUE(ground && proxy);
  RawReader raw(&rosgraph_msgs_msg_dds__Clock__desc, "rt/clock");
  const dds_entity_t w = raw.writer(true);
  // The sertype of rt/clock: from a sample (time 0) of a RELIABLE writer of this participant,
  // taken by its own RELIABLE reader (which a BEST_EFFORT writer would not match).
  const ddsi_sertype* type = nullptr;
  const rosgraph_msgs_msg_dds__Clock_ zero{};
  ASSERT_EQ(dds_write(raw.writer(false), &zero), 0);
  ASSERT_FALSE(raw.take_bytes(&type).empty());
  ASSERT_NE(type, nullptr);

  const auto pose_at = [&](double stamp) {
    dener_dds_pose p{};
    p.stamp = stamp;
    EXPECT_EQ(dener_dds_pose_publish(proxy.get(), 0, &p), DENER_OK) << dener_dds_last_error();
    dener_dds_pose got{};
    for (int i = 0; i < 500; ++i) {
      int32_t fresh = 0;
      EXPECT_EQ(dener_dds_pose_take(ground.get(), 0, &got, &fresh), DENER_OK) << dener_dds_last_error();
      if (fresh) return got;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "no pose came";
    return got;
  };
  int32_t peers = 0;
  for (int i = 0; i < 500 && peers == 0; ++i) {
    ASSERT_EQ(dener_dds_node_matched_get(ground.get(), 0, nullptr, &peers), DENER_OK);
    if (peers == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(peers, 0);
  const auto clock_is = [&](double want) {
    for (int i = 0; i < 500; ++i) {
      double now = -1;
      int32_t valid = 0;
      EXPECT_EQ(dener_dds_node_clock_get(ground.get(), &now, &valid), DENER_OK);
      if (valid && now == want) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  };
  // 42.5 s: sec 42, nanosec 500000000.
  ASSERT_TRUE(RawReader::write_bytes(w, type, {0x00, 0x01, 0x00, 0x00, 42, 0, 0, 0, 0x00, 0x65, 0xcd, 0x1d}));
  ASSERT_TRUE(clock_is(42.5)) << "the ground node's time did not follow /clock";
  const dener_dds_pose a = pose_at(42.25);
  EXPECT_EQ(a.stamp, 42.25);
  EXPECT_GE(a.age, 0.25);
  EXPECT_LT(a.age, 0.25 + 1.0);
  // Frozen: 0.5 s later the clock still says 42.5; a pose stamped 42.5 is 0.5 s old.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const dener_dds_pose b = pose_at(42.5);
  EXPECT_GE(b.age, 0.5) << "a frozen /clock must age the poses";
  EXPECT_LT(b.age, 0.5 + 1.0);
  // Advancing: 43 s (nanosec 0); a pose stamped 43 is fresh again.
  ASSERT_TRUE(RawReader::write_bytes(w, type, {0x00, 0x01, 0x00, 0x00, 43, 0, 0, 0, 0, 0, 0, 0}));
  ASSERT_TRUE(clock_is(43.0));
  const dener_dds_pose c = pose_at(43.0);
  EXPECT_GE(c.age, 0.0);
  EXPECT_LT(c.age, 0.25) << "a pose stamped with the latest /clock is fresh";
  // Setpoints the ground node stamps "now" carry the simulated time.
  RawReader sp(&crazyflie_interfaces_msg_dds__Position__desc, "rt/cf1/cmd_position");
  ASSERT_TRUE(sp.wait_matched());
  dener_dds_setpoint s{};
  ASSERT_EQ(dener_dds_setpoint_publish(ground.get(), 0, &s), DENER_OK) << dener_dds_last_error();
  const std::vector<uint8_t> bytes = sp.take_bytes();
  ASSERT_GE(bytes.size(), 12u);
  EXPECT_EQ(std::vector<uint8_t>(bytes.begin() + 4, bytes.begin() + 12), (std::vector<uint8_t>{43, 0, 0, 0, 0, 0, 0, 0}))
      << hex(bytes);
}

// Before the first /clock a ground node of clock_source ros has no time: ages are NaN, stamps 0.
TEST(DdsWire, NoClockYet) {
  NodePtr ground = make_node(DENER_DDS_ROS2, DENER_DDS_GROUND, DENER_DDS_SETPOINT_POSITION, DENER_DDS_POSES_PER_DRONE,
                             DENER_DDS_CLOCK_ROS);
  NodePtr proxy = make_node(DENER_DDS_ROS2, DENER_DDS_PROXY);
  ASSERT_TRUE(ground && proxy);
  int32_t peers = 0;
  for (int i = 0; i < 500 && peers == 0; ++i) {
    ASSERT_EQ(dener_dds_node_matched_get(ground.get(), 0, nullptr, &peers), DENER_OK);
    if (peers == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(peers, 0);
  dener_dds_pose p{};
  p.stamp = 5.0;
  ASSERT_EQ(dener_dds_pose_publish(proxy.get(), 0, &p), DENER_OK);
  dener_dds_pose got{};
  int32_t fresh = 0;
  for (int i = 0; i < 500 && !fresh; ++i) {
    ASSERT_EQ(dener_dds_pose_take(ground.get(), 0, &got, &fresh), DENER_OK);
    if (!fresh) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fresh);
  EXPECT_EQ(got.stamp, 5.0);
  EXPECT_TRUE(std::isnan(got.age)) << got.age;
  double now = -1;
  int32_t valid = 1;
  ASSERT_EQ(dener_dds_node_clock_get(ground.get(), &now, &valid), DENER_OK);
  EXPECT_EQ(valid, 0);
  EXPECT_EQ(now, 0.0);
}

// ROS 2 graph presence (ros_node_name), against rmw_dds_common's message definitions as of
// Iron (rmw_dds_common/msg/Gid.msg "char[16] data"; NodeEntitiesInfo.msg "string<=256
// node_namespace, string<=256 node_name, Gid[] reader_gid_seq, Gid[] writer_gid_seq";
// ParticipantEntitiesInfo.msg "Gid gid, NodeEntitiesInfo[] node_entities_info_seq") and what
// rmw_cyclonedds puts in them: the GIDs are the DDS GUIDs of the participant and of the node's
// endpoints, which the test learns from discovery (DCPSParticipant, DCPSPublication,
// DCPSSubscription), not from the node. XCDR1: a Gid is 16 bytes with no alignment, every
// sequence count and string length a uint32 aligned to 4.
TEST(DdsWire, DiscoveryInfoBytes) {
  static const char* const names[] = {"cf1"};
  static const std::string config = loopback_config();
  dener_dds_options o;
  ASSERT_EQ(dener_dds_options_default(&o, sizeof o), DENER_OK);
  o.mode = DENER_DDS_ROS2;
  o.role = DENER_DDS_GROUND;
  o.domain_id = test_domain();
  o.config = config.c_str();
  o.drone_names = names;
  o.n_drones = 1;
  o.ros_node_name = "dener_deploy";
  dener_dds_node* raw_node = nullptr;
  ASSERT_EQ(dener_dds_node_create(&o, &raw_node), DENER_OK) << dener_dds_last_error();
  NodePtr node(raw_node);

  // A TRANSIENT_LOCAL reader made after the node wrote: it still gets the sample, as a ROS 2
  // tool started later does.
  RawReader raw(&rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc, "ros_discovery_info", true);
  const std::vector<uint8_t> got = raw.take_bytes();
  ASSERT_FALSE(got.empty()) << "no ParticipantEntitiesInfo for a late TRANSIENT_LOCAL reader";

  // The node's endpoints: writers cmd_position, emergency stop, ros_discovery_info; readers pose
  // and emergency stop.
  const auto peers = raw.peers(5);
  ASSERT_EQ(peers.size(), 1u) << "one other participant: the node's";
  const std::vector<uint8_t> participant(peers.begin()->first.begin(), peers.begin()->first.end());
  const RawReader::Peer& peer = peers.begin()->second;
  EXPECT_TRUE(peer.has_user_data);
  EXPECT_EQ(peer.user_data, "enclave=/;") << "rmw_cyclonedds's participant user_data";
  const auto guid_of = [](const std::vector<std::pair<std::string, std::vector<uint8_t>>>& list,
                          const std::string& topic) {
    for (const auto& [t, g] : list)
      if (t == topic) return g;
    ADD_FAILURE() << "no endpoint on " << topic;
    return std::vector<uint8_t>(16, 0);
  };
  ASSERT_EQ(peer.writers.size(), 3u);
  ASSERT_EQ(peer.readers.size(), 2u);
  const std::vector<uint8_t> w_setpoint = guid_of(peer.writers, "rt/cf1/cmd_position");
  const std::vector<uint8_t> w_estop = guid_of(peer.writers, "rt/dener/emergency_stop");
  const std::vector<uint8_t> r_pose = guid_of(peer.readers, "rt/cf1/pose");
  const std::vector<uint8_t> r_estop = guid_of(peer.readers, "rt/dener/emergency_stop");
  guid_of(peer.writers, "ros_discovery_info");  // the participant's: not listed in the node

  // The layout by hand: payload offsets 0 gid (16), 16 one node, 20 namespace "/" (length 2,
  // 2 bytes of padding), 28 node_name "dener_deploy" (length 13, 3 bytes of padding), 48 two
  // reader GIDs, 84 two writer GIDs; 120 bytes.
  std::vector<uint8_t> literal = {0x00, 0x01, 0x00, 0x00};  // CDR_LE, options 0
  const auto append = [&](std::initializer_list<uint8_t> b) { literal.insert(literal.end(), b); };
  const auto append_gid = [&](const std::vector<uint8_t>& g) { literal.insert(literal.end(), g.begin(), g.end()); };
  append_gid(participant);                          //   0: gid
  append({0x01, 0x00, 0x00, 0x00});                 //  16: node_entities_info_seq: 1 node
  append({0x02, 0x00, 0x00, 0x00, '/', 0x00, 0x00, 0x00});  // 20: node_namespace "/", NUL, padding
  append({0x0d, 0x00, 0x00, 0x00});                 //  28: node_name length 13
  append({'d', 'e', 'n', 'e', 'r', '_', 'd', 'e', 'p', 'l', 'o', 'y', 0x00, 0x00, 0x00, 0x00});  // 32
  append({0x02, 0x00, 0x00, 0x00});                 //  48: reader_gid_seq: 2
  append_gid(r_pose);                               //  52
  append_gid(r_estop);                              //  68
  append({0x02, 0x00, 0x00, 0x00});                 //  84: writer_gid_seq: 2
  append_gid(w_setpoint);                           //  88
  append_gid(w_estop);                              // 104 (120 bytes)
  ASSERT_EQ(literal.size(), 4u + 120u);
  const std::vector<uint8_t> encoded = Cdr()
                                           .raw(participant)
                                           .u32(1)
                                           .str("/")
                                           .str("dener_deploy")
                                           .u32(2).raw(r_pose).raw(r_estop)
                                           .u32(2).raw(w_setpoint).raw(w_estop)
                                           .bytes();
  EXPECT_EQ(literal, encoded) << "the test's own encoder disagrees with the literal";
  EXPECT_EQ(got, literal) << "got      " << hex(got) << "\nexpected " << hex(literal);

  // rmw_cyclonedds's QoS for ros_discovery_info: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1; XCDR1.
  dds_qos_t* q = raw.writer_qos("ros_discovery_info");
  ASSERT_NE(q, nullptr);
  dds_reliability_kind_t rel{};
  dds_duration_t blocking = 0;
  ASSERT_TRUE(dds_qget_reliability(q, &rel, &blocking));
  EXPECT_EQ(rel, DDS_RELIABILITY_RELIABLE);
  dds_durability_kind_t dur{};
  ASSERT_TRUE(dds_qget_durability(q, &dur));
  EXPECT_EQ(dur, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_history_kind_t hist{};
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(q, &hist, &depth));  // Cyclone's discovery carries the history
  EXPECT_EQ(hist, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 1);
  uint32_t n = 0;
  dds_data_representation_id_t* ids = nullptr;
  ASSERT_TRUE(dds_qget_data_representation(q, &n, &ids));
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(ids[0], DDS_DATA_REPRESENTATION_XCDR1);
  dds_free(ids);
  dds_delete_qos(q);
}

// Without ros_node_name a node has no graph entry and no user_data; the name's rules.
TEST(DdsWire, NoGraphEntryByDefault) {
  NodePtr node = make_node(DENER_DDS_ROS2, DENER_DDS_PROXY);
  ASSERT_TRUE(node);
  RawReader raw(&rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc, "ros_discovery_info", true);
  const auto peers = raw.peers(6);  // proxy: 2 x 2 setpoint readers, 2 pose writers, estop x 2
  ASSERT_EQ(peers.size(), 1u);
  EXPECT_FALSE(peers.begin()->second.has_user_data);
  for (const auto& [topic, guid] : peers.begin()->second.writers) EXPECT_NE(topic, "ros_discovery_info");

  dener_dds_options o;
  ASSERT_EQ(dener_dds_options_default(&o, sizeof o), DENER_OK);
  EXPECT_EQ(o.ros_node_name, nullptr);
  static const char* const names[] = {"cf1"};
  o.drone_names = names;
  o.n_drones = 1;
  o.ros_node_name = "dener_deploy";
  dener_dds_node* n = nullptr;
  EXPECT_EQ(dener_dds_node_create(&o, &n), DENER_ERR_INVALID_ARGUMENT);  // native mode
  EXPECT_NE(std::string(dener_dds_last_error()).find("ros_node_name needs mode = ros2"), std::string::npos)
      << dener_dds_last_error();
  o.mode = DENER_DDS_ROS2;
  const std::string long_name(256, 'n');
  for (const char* bad : {"", "9lives", "dener-deploy", "ns/dener", long_name.c_str()}) {
    o.ros_node_name = bad;
    EXPECT_EQ(dener_dds_node_create(&o, &n), DENER_ERR_INVALID_ARGUMENT) << bad;
    EXPECT_NE(std::string(dener_dds_last_error()).find("ros_node_name"), std::string::npos) << dener_dds_last_error();
    EXPECT_EQ(n, nullptr);
  }
}

// ---------------------------------------------------------------------------------------------
// ROS 2 services (services crazyswarm2), against rmw_cyclonedds's layout (rmw_cyclonedds_cpp
// serdata.hpp cdds_request_header_t and Serialization.cpp, branch rolling 854b89d): after the
// encapsulation header, the uint64 client identity (rmw_send_request: the client's request
// writer's instance handle), the int64 sequence number, then the .srv's fields
// (crazyflie_interfaces/srv/Takeoff.srv: uint8 group_mask, float32 height,
// builtin_interfaces/Duration duration; an empty half: rosidl's uint8
// structure_needs_at_least_one_member).

NodePtr make_service_node(int32_t role) {
  return make_node(DENER_DDS_ROS2, role, DENER_DDS_SETPOINT_POSITION, DENER_DDS_POSES_PER_DRONE, DENER_DDS_CLOCK_SYSTEM,
                   DENER_DDS_SERVICES_CRAZYSWARM2);
}

bool wait_service_ready(const dener_dds_node* node, int32_t service) {
  for (int i = 0; i < 500; ++i) {
    int32_t ready = 0;
    if (dener_dds_service_ready_get(node, service, &ready) == DENER_OK && ready) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// rmw_cyclonedds's clientid of a participant's n-th client (rmw_node.cpp get_unique_csid and
// csid_to_string), written out here: the GUID's 12-byte prefix, the counter big-endian, hex
// bytes joined by '.', the first right-aligned in 2 characters.
std::string rmw_csid(const std::string& participant_guid, uint32_t n) {
  std::string s;
  char buf[8];
  for (int i = 0; i < 16; ++i) {
    const unsigned b = i < 12 ? static_cast<uint8_t>(participant_guid[static_cast<size_t>(i)])
                              : (n >> (8 * (15 - i))) & 0xffu;
    std::snprintf(buf, sizeof buf, i == 0 ? "%2x" : ".%x", b);
    s += buf;
  }
  return s;
}

TEST(DdsWire, ServiceRequestBytes) {
  // A stand-in server: a reader of the requests and a writer of the replies.
  RawReader requests(&crazyflie_interfaces_srv_dds__Takeoff_Request__desc, "rq/all/takeoffRequest");
  RawReader replies(&crazyflie_interfaces_srv_dds__Takeoff_Response__desc, "rr/all/takeoffReply");
  const dds_entity_t server = replies.writer(false);
  NodePtr node = make_service_node(DENER_DDS_GROUND);
  dener_dds_service_request req{};
  req.service = DENER_DDS_SERVICE_TAKEOFF;
  int64_t seq = 0;
  int32_t ready = 1;
  ASSERT_EQ(dener_dds_service_ready_get(node.get(), DENER_DDS_SERVICE_TAKEOFF, &ready), DENER_OK);
  ASSERT_TRUE(wait_service_ready(node.get(), DENER_DDS_SERVICE_TAKEOFF)) << "the stand-in server never matched";

  req.group_mask = 3;
  req.height = 0.75;   // exact in float32: 0x3f400000
  req.duration = 2.5;  // 2 s + 500000000 ns
  ASSERT_EQ(dener_dds_service_call(node.get(), &req, &seq), DENER_OK) << dener_dds_last_error();
  EXPECT_EQ(seq, 1);
  dds_instance_handle_t writer = 0;
  const std::vector<uint8_t> got = requests.take_bytes(nullptr, &writer);
  ASSERT_FALSE(got.empty()) << "no request on rq/all/takeoffRequest";
  ASSERT_NE(writer, 0u);

  // The layout by hand: 0 client (8), 8 seq (8), 16 group_mask, 3 bytes of padding, 20 height,
  // 24 duration.sec, 28 duration.nanosec; 32 bytes. The client is the request writer's instance
  // handle, here as Cyclone's sample info names the writer (publication_handle; the node and
  // this reader share the process, so it is the writer's own handle).
  std::vector<uint8_t> literal = {0x00, 0x01, 0x00, 0x00};
  for (int k = 0; k < 8; ++k) literal.push_back(static_cast<uint8_t>(writer >> (8 * k)));  // 0: client
  literal.insert(literal.end(), {0x01, 0, 0, 0, 0, 0, 0, 0});                            // 8: seq 1
  literal.insert(literal.end(), {0x03, 0x00, 0x00, 0x00});                               // 16: group_mask 3
  literal.insert(literal.end(), {0x00, 0x00, 0x40, 0x3f});                               // 20: height 0.75f
  literal.insert(literal.end(), {0x02, 0x00, 0x00, 0x00});                               // 24: sec 2
  literal.insert(literal.end(), {0x00, 0x65, 0xcd, 0x1d});                               // 28: 500000000 ns
  ASSERT_EQ(literal.size(), 4u + 32u);
  const std::vector<uint8_t> encoded =
      Cdr().u64(writer).i64(1).raw({3}).f32(0.75f).i32(2).u32(500000000).bytes();
  EXPECT_EQ(literal, encoded) << "the test's own encoder disagrees with the literal";
  EXPECT_EQ(got, literal) << "got      " << hex(got) << "\nexpected " << hex(literal);

  // rmw_qos_profile_services_default: RELIABLE, VOLATILE, KEEP_LAST 10; XCDR1; and the client's
  // id in the user_data, from this participant's GUID as discovery publishes it.
  // (The stand-in's two participants are peers too: the node's is the one with the writer.)
  const auto peers = requests.peers(8);
  std::string node_guid;
  for (const auto& [guid, peer] : peers)
    for (const auto& [topic, endpoint] : peer.writers)
      if (topic == "rq/all/takeoffRequest") node_guid = guid;
  ASSERT_EQ(node_guid.size(), 16u) << "discovery shows no writer of rq/all/takeoffRequest";
  dds_qos_t* q = requests.writer_qos("rq/all/takeoffRequest");
  ASSERT_NE(q, nullptr);
  dds_history_kind_t hk{};
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(q, &hk, &depth));
  EXPECT_EQ(hk, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 10);
  void* ud = nullptr;
  size_t ud_size = 0;
  ASSERT_TRUE(dds_qget_userdata(q, &ud, &ud_size));
  EXPECT_EQ(std::string(static_cast<const char*>(ud), ud_size), "clientid=" + rmw_csid(node_guid, 1) + ";");
  dds_free(ud);
  expect_writer_qos(q);  // deletes q

  // The replies: one with another client's identity (rmw_take_response drops it), then this
  // client's, both as the server's writer sends them.
  crazyflie_interfaces_srv_dds__Takeoff_Response_ other{};
  other.header.guid = writer + 1;
  other.header.seq = 1;
  ASSERT_EQ(dds_write(server, &other), 0);
  crazyflie_interfaces_srv_dds__Takeoff_Response_ mine{};
  mine.header.guid = writer;
  mine.header.seq = 2;  // not asked for yet: kept all the same, so its arrival shows the other was taken
  ASSERT_EQ(dds_write(server, &mine), 0);
  int32_t replied = 0;
  for (int i = 0; i < 500 && !replied; ++i) {
    ASSERT_EQ(dener_dds_service_reply_take(node.get(), DENER_DDS_SERVICE_TAKEOFF, 2, &replied), DENER_OK);
    if (!replied) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(replied, 1) << "this client's reply never came";
  ASSERT_EQ(dener_dds_service_reply_take(node.get(), DENER_DDS_SERVICE_TAKEOFF, 1, &replied), DENER_OK);
  EXPECT_EQ(replied, 0) << "another client's reply counted as this one's";
}

TEST(DdsWire, ServiceReplyBytes) {
  // A stand-in client: a writer of emergency requests and a reader of the replies.
  RawReader replies(&std_srvs_srv_dds__Empty_Response__desc, "rr/all/emergencyReply");
  RawReader requests(&std_srvs_srv_dds__Empty_Request__desc, "rq/all/emergencyRequest");
  const dds_entity_t client = requests.writer(false);
  NodePtr node = make_service_node(DENER_DDS_PROXY);
  ASSERT_TRUE(wait_service_ready(node.get(), DENER_DDS_SERVICE_EMERGENCY)) << "the stand-in client never matched";
  for (int i = 0; i < 500; ++i) {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(client, &st) == 0 && st.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  std_srvs_srv_dds__Empty_Request_ m{};
  m.header.guid = 0x0102030405060708u;
  m.header.seq = 42;
  ASSERT_EQ(dds_write(client, &m), 0);
  dener_dds_service_request req{};
  int32_t fresh = 0;
  for (int i = 0; i < 500 && !fresh; ++i) {
    ASSERT_EQ(dener_dds_service_request_take(node.get(), &req, &fresh), DENER_OK) << dener_dds_last_error();
    if (!fresh) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(fresh, 1) << "the proxy never took the request";
  EXPECT_EQ(req.service, DENER_DDS_SERVICE_EMERGENCY);
  EXPECT_EQ(req.seq, 42);
  EXPECT_EQ(req.client, 0x0102030405060708u);
  ASSERT_EQ(dener_dds_service_reply_send(node.get(), &req), DENER_OK) << dener_dds_last_error();

  // 0 client, 8 seq 42, 16 structure_needs_at_least_one_member 0: 17 bytes. Cyclone pads a
  // payload to a multiple of 4 and says how much in the options' low two bits (00 03: 3 bytes),
  // as the XCDR rules allow; a reader (rmw_cyclonedds's too) ignores what follows the fields.
  const std::vector<uint8_t> literal = {0x00, 0x01, 0x00, 0x03, 0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01,
                                        0x2a, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00};
  const std::vector<uint8_t> got = replies.take_bytes();
  EXPECT_EQ(got, literal) << "got      " << hex(got) << "\nexpected " << hex(literal);
  expect_writer_qos(replies.writer_qos("rr/all/emergencyReply"));  // deletes it
}

TEST(DdsWire, ServiceCallsAreChecked) {
  NodePtr ground = make_service_node(DENER_DDS_GROUND);
  dener_dds_service_request req{};
  int64_t seq = 0;
  req.service = DENER_DDS_SERVICE_LAND;
  // No server: nothing is sent.
  EXPECT_EQ(dener_dds_service_call(ground.get(), &req, &seq), DENER_ERR_STATE);
  EXPECT_NE(std::string(dener_dds_last_error()).find("no server of /all/land"), std::string::npos)
      << dener_dds_last_error();
  req.group_mask = 256;
  EXPECT_EQ(dener_dds_service_call(ground.get(), &req, &seq), DENER_ERR_INVALID_ARGUMENT);
  req.group_mask = 0;
  req.duration = -1;
  EXPECT_EQ(dener_dds_service_call(ground.get(), &req, &seq), DENER_ERR_INVALID_ARGUMENT);
  req.duration = 1;
  req.height = NAN;
  EXPECT_EQ(dener_dds_service_call(ground.get(), &req, &seq), DENER_ERR_INVALID_ARGUMENT);
  req.service = DENER_DDS_SERVICE_COUNT;
  EXPECT_EQ(dener_dds_service_call(ground.get(), &req, &seq), DENER_ERR_INVALID_ARGUMENT);
  int32_t fresh = 0;
  EXPECT_EQ(dener_dds_service_request_take(ground.get(), &req, &fresh), DENER_ERR_STATE);
  EXPECT_EQ(dener_dds_service_name(DENER_DDS_SERVICE_NOTIFY_SETPOINTS_STOP), std::string("/all/notify_setpoints_stop"));
  EXPECT_EQ(dener_dds_service_name(-1), nullptr);
  // A node without services.
  NodePtr plain = make_node(DENER_DDS_ROS2, DENER_DDS_GROUND);
  int32_t ready = 0;
  EXPECT_EQ(dener_dds_service_ready_get(plain.get(), 0, &ready), DENER_ERR_STATE);
}

}  // namespace
