// libdener_dds through dds.h: options and their checks, a ground station and a proxy in one
// process exchanging setpoints, poses, emergency stops and the fleet status in both wire
// modes, and the error paths. Loopback-only Cyclone config, a domain per test process.
#include <dener/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>
#include <cstddef>

#include <unistd.h>

#include "test_domain.h"

namespace {

// 100 .. 199 (the loop tests' drivers take 1 .. 99).
uint32_t test_domain() { return dener_test_domain(100, 199); }

const char* const kNames[] = {"cf1", "cf2", "cf3"};

struct NodeDeleter {
  void operator()(dener_dds_node* n) const { dener_dds_node_destroy(n); }
};
using NodePtr = std::unique_ptr<dener_dds_node, NodeDeleter>;

dener_dds_options options(int32_t mode, int32_t role) {
  static const std::string config = std::string("file://") + DENER_DDS_LOOPBACK_XML;
  dener_dds_options o;
  EXPECT_EQ(dener_dds_options_default(&o, sizeof o), DENER_OK);
  o.mode = mode;
  o.role = role;
  o.domain_id = test_domain();
  o.config = config.c_str();
  o.drone_names = kNames;
  o.n_drones = 3;
  return o;
}

NodePtr make(const dener_dds_options& o) {
  dener_dds_node* n = nullptr;
  EXPECT_EQ(dener_dds_node_create(&o, &n), DENER_OK) << dener_dds_last_error();
  return NodePtr(n);
}

// Polls until pred() holds (true) or 5 s pass (false).
bool eventually(const std::function<bool()>& pred) {
  for (int i = 0; i < 500; ++i) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

bool wait_matched(dener_dds_node* ground, dener_dds_node* proxy, int32_t drone) {
  return eventually([&] {
    int32_t a = 0, b = 0, c = 0, d = 0;
    dener_dds_node_matched_get(ground, drone, &a, &b);
    dener_dds_node_matched_get(proxy, drone, &c, &d);
    return a > 0 && b > 0 && c > 0 && d > 0;
  });
}

std::string topic(const dener_dds_node* n, int32_t which, int32_t drone) {
  char buf[128];
  if (dener_dds_node_topic_name_get(n, which, drone, buf, sizeof buf, nullptr) != DENER_OK) return "<error>";
  return buf;
}

TEST(DdsOptions, Defaults) {
  dener_dds_options o;
  ASSERT_EQ(dener_dds_options_default(&o, sizeof o), DENER_OK);
  EXPECT_EQ(o.struct_size, sizeof o);
  EXPECT_EQ(o.mode, DENER_DDS_NATIVE);
  EXPECT_EQ(o.role, DENER_DDS_GROUND);
  EXPECT_EQ(o.setpoint_type, DENER_DDS_SETPOINT_POSITION);
  EXPECT_EQ(o.domain_id, 0u);
  EXPECT_EQ(o.config, nullptr);
  EXPECT_EQ(o.n_drones, 0);
  EXPECT_EQ(dener_dds_options_default(&o, sizeof o - 1), DENER_ERR_STRUCT_SIZE);
  EXPECT_NE(std::string(dener_dds_last_error()).find("struct_size"), std::string::npos);
  EXPECT_EQ(dener_dds_options_default(nullptr, sizeof o), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(dener_dds_abi_version(), DENER_DDS_ABI_VERSION);
}

TEST(DdsOptions, Rejected) {
  dener_dds_node* n = reinterpret_cast<dener_dds_node*>(0x1);
  auto expect_bad = [&](dener_dds_options o, dener_status st, const char* word) {
    n = reinterpret_cast<dener_dds_node*>(0x1);
    EXPECT_EQ(dener_dds_node_create(&o, &n), st) << word;
    EXPECT_EQ(n, nullptr) << word;  // *out is cleared on failure
    EXPECT_NE(std::string(dener_dds_last_error()).find(word), std::string::npos)
        << "'" << dener_dds_last_error() << "' should name " << word;
  };
  const dener_dds_options good = options(DENER_DDS_NATIVE, DENER_DDS_GROUND);
  dener_dds_options o = good;
  o.mode = 2;
  expect_bad(o, DENER_ERR_INVALID_ARGUMENT, "mode");
  o = good;
  o.role = -1;
  expect_bad(o, DENER_ERR_INVALID_ARGUMENT, "role");
  o = good;
  o.setpoint_type = 7;
  expect_bad(o, DENER_ERR_INVALID_ARGUMENT, "setpoint_type");
  o = good;
  o.domain_id = 233;
  expect_bad(o, DENER_ERR_INVALID_ARGUMENT, "domain_id");
  o = good;
  o.n_drones = 0;
  expect_bad(o, DENER_ERR_INVALID_ARGUMENT, "n_drones");
  o = good;
  o.drone_names = nullptr;
  expect_bad(o, DENER_ERR_NULL_POINTER, "drone_names");
  const char* const dup[] = {"cf1", "cf2", "cf1"};
  o = good;
  o.drone_names = dup;
  expect_bad(o, DENER_ERR_INVALID_ARGUMENT, "twice");
  const char* const slash[] = {"cf1", "cf/2", "cf3"};
  o.drone_names = slash;
  expect_bad(o, DENER_ERR_INVALID_ARGUMENT, "drone_names[1]");
  const char* const digit[] = {"1cf", "cf2", "cf3"};
  o.drone_names = digit;
  expect_bad(o, DENER_ERR_INVALID_ARGUMENT, "letter");
  const char* const empty[] = {"cf1", "", "cf3"};
  o.drone_names = empty;
  expect_bad(o, DENER_ERR_INVALID_ARGUMENT, "drone_names[1]");
  const char* const null_name[] = {"cf1", "cf2", nullptr};
  o.drone_names = null_name;
  expect_bad(o, DENER_ERR_NULL_POINTER, "drone_names[2]");
  o = good;
  o.frame_id = "w\norld";
  expect_bad(o, DENER_ERR_INVALID_ARGUMENT, "frame_id");
  o = good;
  o.config = "";
  expect_bad(o, DENER_ERR_INVALID_ARGUMENT, "config");
  o = good;
  o.struct_size = 2;
  expect_bad(o, DENER_ERR_STRUCT_SIZE, "struct_size");
  o = good;
  o.struct_size = sizeof o + 8;
  expect_bad(o, DENER_ERR_STRUCT_SIZE, "struct_size");
  EXPECT_EQ(dener_dds_node_create(nullptr, &n), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(dener_dds_node_create(&good, nullptr), DENER_ERR_NULL_POINTER);
  dener_dds_node_destroy(nullptr);  // does nothing
}

TEST(DdsOptions, BadConfigIsAnIoError) {
  dener_dds_options o = options(DENER_DDS_NATIVE, DENER_DDS_GROUND);
  o.config = "<CycloneDDS><Domain><General><NoSuchElement/></General></Domain></CycloneDDS>";
  dener_dds_node* n = nullptr;
  EXPECT_EQ(dener_dds_node_create(&o, &n), DENER_ERR_IO);
  EXPECT_EQ(n, nullptr);
  EXPECT_NE(std::string(dener_dds_last_error()).find("dds_create_domain"), std::string::npos) << dener_dds_last_error();
}

class DdsModes : public ::testing::TestWithParam<int32_t> {};

TEST_P(DdsModes, TopicNames) {
  const int32_t mode = GetParam();
  NodePtr g = make(options(mode, DENER_DDS_GROUND));
  ASSERT_TRUE(g);
  if (mode == DENER_DDS_ROS2) {
    EXPECT_EQ(topic(g.get(), DENER_DDS_TOPIC_SETPOINT, 1), "rt/cf2/cmd_position");
    EXPECT_EQ(topic(g.get(), DENER_DDS_TOPIC_POSE, 2), "rt/cf3/pose");
    EXPECT_EQ(topic(g.get(), DENER_DDS_TOPIC_ESTOP, 0), "rt/dener/emergency_stop");
    char buf[8];
    EXPECT_EQ(dener_dds_node_topic_name_get(g.get(), DENER_DDS_TOPIC_STATUS, 0, buf, sizeof buf, nullptr), DENER_ERR_STATE);
  } else {
    EXPECT_EQ(topic(g.get(), DENER_DDS_TOPIC_SETPOINT, 1), "dener/cf2/setpoint");
    EXPECT_EQ(topic(g.get(), DENER_DDS_TOPIC_POSE, 2), "dener/cf3/pose");
    EXPECT_EQ(topic(g.get(), DENER_DDS_TOPIC_ESTOP, 0), "dener/emergency_stop");
    EXPECT_EQ(topic(g.get(), DENER_DDS_TOPIC_STATUS, 0), "dener/fleet_status");
  }
  char small[4];
  size_t needed = 0;
  EXPECT_EQ(dener_dds_node_topic_name_get(g.get(), DENER_DDS_TOPIC_SETPOINT, 0, small, sizeof small, &needed),
            DENER_ERR_BUFFER_TOO_SMALL);
  EXPECT_EQ(needed, topic(g.get(), DENER_DDS_TOPIC_SETPOINT, 0).size() + 1);
  EXPECT_EQ(dener_dds_node_topic_name_get(g.get(), DENER_DDS_TOPIC_SETPOINT, 3, small, sizeof small, &needed),
            DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(dener_dds_node_topic_name_get(g.get(), 9, 0, small, sizeof small, &needed), DENER_ERR_INVALID_ARGUMENT);
  int32_t n = 0, m = -1, r = -1;
  ASSERT_EQ(dener_dds_node_info_get(g.get(), &n, &m, &r), DENER_OK);
  EXPECT_EQ(n, 3);
  EXPECT_EQ(m, mode);
  EXPECT_EQ(r, DENER_DDS_GROUND);
}

TEST_P(DdsModes, SetpointsAndPosesRoundTrip) {
  const int32_t mode = GetParam();
  NodePtr g = make(options(mode, DENER_DDS_GROUND));
  NodePtr p = make(options(mode, DENER_DDS_PROXY));
  ASSERT_TRUE(g && p);
  ASSERT_TRUE(wait_matched(g.get(), p.get(), 1));

  dener_dds_setpoint sp{};
  sp.x = 0.5;
  sp.y = -0.25;
  sp.z = 0.4;
  sp.yaw = 0.3;
  sp.vx = 0.1;
  sp.mode = 2;
  // Two setpoints before a take: the newer one is handed over.
  ASSERT_EQ(dener_dds_setpoint_publish(g.get(), 1, &sp), DENER_OK) << dener_dds_last_error();
  sp.x = 0.75;
  ASSERT_EQ(dener_dds_setpoint_publish(g.get(), 1, &sp), DENER_OK);
  dener_dds_setpoint got{};
  int32_t fresh = 0;
  const double t0 = dener_dds_clock_realtime();
  ASSERT_TRUE(eventually([&] {
    dener_dds_setpoint s{};
    int32_t f = 0;
    EXPECT_EQ(dener_dds_setpoint_take(p.get(), 1, &s, &f), DENER_OK) << dener_dds_last_error();
    if (f) got = s;
    return got.x == 0.75;
  }));
  // ros2's cmd_position carries float32 and degrees; native carries doubles.
  const double tol = mode == DENER_DDS_ROS2 ? 1e-6 : 0.0;
  EXPECT_NEAR(got.x, 0.75, tol);
  EXPECT_NEAR(got.y, -0.25, tol);
  EXPECT_NEAR(got.z, 0.4, tol);
  EXPECT_NEAR(got.yaw, 0.3, tol);
  EXPECT_EQ(got.type, DENER_DDS_SETPOINT_POSITION);
  EXPECT_NEAR(got.stamp, t0, 5.0);
  EXPECT_GT(got.received, 0.0);
  if (mode == DENER_DDS_NATIVE) {
    EXPECT_EQ(got.mode, 2);
    EXPECT_EQ(got.vx, 0.1);
    EXPECT_EQ(got.seq, 2u);
  } else {
    EXPECT_EQ(got.vx, 0.0);  // Position_ has no velocity
  }
  // Nothing new: fresh 0 and the struct untouched.
  dener_dds_setpoint keep = got;
  ASSERT_EQ(dener_dds_setpoint_take(p.get(), 1, &keep, &fresh), DENER_OK);
  EXPECT_EQ(fresh, 0);
  EXPECT_EQ(keep.x, got.x);
  // Other drones got nothing.
  ASSERT_EQ(dener_dds_setpoint_take(p.get(), 0, &keep, &fresh), DENER_OK);
  EXPECT_EQ(fresh, 0);

  // A pose, NaN included, comes through as sent: rejecting it is the controller's job.
  ASSERT_TRUE(wait_matched(g.get(), p.get(), 2));
  dener_dds_pose pose{};
  pose.x = std::numeric_limits<double>::quiet_NaN();
  pose.y = 1.25;
  pose.z = 0.5;
  pose.yaw = -2.0;
  ASSERT_EQ(dener_dds_pose_publish(p.get(), 2, &pose), DENER_OK) << dener_dds_last_error();
  dener_dds_pose pin{};
  ASSERT_TRUE(eventually([&] {
    int32_t f = 0;
    EXPECT_EQ(dener_dds_pose_take(g.get(), 2, &pin, &f), DENER_OK);
    return f == 1;
  }));
  EXPECT_TRUE(std::isnan(pin.x));
  EXPECT_EQ(pin.y, 1.25);
  EXPECT_EQ(pin.z, 0.5);
  EXPECT_NEAR(pin.yaw, -2.0, 1e-12);  // ros2: through the quaternion
  EXPECT_NEAR(pin.age, 0.0, 5.0);
  EXPECT_NEAR(pin.received, dener_dds_clock_monotonic(), 5.0);
  if (mode == DENER_DDS_NATIVE) {
    EXPECT_EQ(pin.seq, 1u);
  }
}

TEST_P(DdsModes, EmergencyStop) {
  const int32_t mode = GetParam();
  NodePtr g = make(options(mode, DENER_DDS_GROUND));
  NodePtr p = make(options(mode, DENER_DDS_PROXY));
  ASSERT_TRUE(g && p);
  ASSERT_TRUE(wait_matched(g.get(), p.get(), 0));
  // The e-stop endpoints match on their own; wait until an engage gets through.
  int32_t engaged = 0, released = 0;
  ASSERT_TRUE(eventually([&] {
    EXPECT_EQ(dener_dds_estop_publish(p.get(), 1, "test"), DENER_OK) << dener_dds_last_error();
    int32_t e = 0;
    EXPECT_EQ(dener_dds_estop_take(g.get(), &e, nullptr), DENER_OK);
    return e == 1;
  }));
  // An engage followed by a release before the take: both are reported.
  ASSERT_EQ(dener_dds_estop_publish(p.get(), 1, nullptr), DENER_OK);
  ASSERT_EQ(dener_dds_estop_publish(p.get(), 0, nullptr), DENER_OK);
  bool both = eventually([&] {
    int32_t e = 0, r = 0;
    EXPECT_EQ(dener_dds_estop_take(g.get(), &e, &r), DENER_OK);
    engaged |= e;
    released |= r;
    return engaged && released;
  });
  EXPECT_TRUE(both);
  // A node does not read its own e-stop.
  ASSERT_EQ(dener_dds_estop_publish(g.get(), 1, nullptr), DENER_OK);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_EQ(dener_dds_estop_take(g.get(), &engaged, &released), DENER_OK);
  EXPECT_EQ(engaged, 0);
  EXPECT_EQ(released, 0);
  EXPECT_EQ(dener_dds_estop_publish(g.get(), 1, "bad\x01reason"), DENER_ERR_INVALID_ARGUMENT);
}

TEST_P(DdsModes, RoleAndArgumentErrors) {
  const int32_t mode = GetParam();
  NodePtr g = make(options(mode, DENER_DDS_GROUND));
  NodePtr p = make(options(mode, DENER_DDS_PROXY));
  ASSERT_TRUE(g && p);
  dener_dds_setpoint sp{};
  dener_dds_pose pose{};
  int32_t fresh = 0;
  EXPECT_EQ(dener_dds_setpoint_take(g.get(), 0, &sp, &fresh), DENER_ERR_STATE);
  EXPECT_EQ(dener_dds_setpoint_publish(p.get(), 0, &sp), DENER_ERR_STATE);
  EXPECT_EQ(dener_dds_pose_publish(g.get(), 0, &pose), DENER_ERR_STATE);
  EXPECT_EQ(dener_dds_pose_take(p.get(), 0, &pose, &fresh), DENER_ERR_STATE);
  EXPECT_EQ(dener_dds_setpoint_publish(g.get(), 3, &sp), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(dener_dds_setpoint_publish(g.get(), -1, &sp), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(dener_dds_setpoint_publish(g.get(), 0, nullptr), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(dener_dds_setpoint_publish(nullptr, 0, &sp), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(dener_dds_pose_take(g.get(), 0, &pose, nullptr), DENER_ERR_NULL_POINTER);
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    dener_dds_setpoint b{};
    b.z = bad;
    EXPECT_EQ(dener_dds_setpoint_publish(g.get(), 0, &b), DENER_ERR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(dener_dds_last_error()).find("not finite"), std::string::npos);
  }
  int32_t modes[3] = {1, 2, 3};
  EXPECT_EQ(dener_dds_status_publish(g.get(), 0, modes, 2), DENER_ERR_BUFFER_TOO_SMALL);
  if (mode == DENER_DDS_ROS2) {
    EXPECT_EQ(dener_dds_status_publish(g.get(), 0, modes, 3), DENER_ERR_STATE);
  }
  EXPECT_EQ(dener_dds_node_matched_get(g.get(), 5, nullptr, nullptr), DENER_ERR_INVALID_ARGUMENT);
}

INSTANTIATE_TEST_SUITE_P(Wire, DdsModes, ::testing::Values(DENER_DDS_NATIVE, DENER_DDS_ROS2),
                         [](const ::testing::TestParamInfo<int32_t>& i) {
                           return std::string(i.param == DENER_DDS_NATIVE ? "native" : "ros2");
                         });

TEST(DdsRos2, FullStateRoundTrip) {
  dener_dds_options go = options(DENER_DDS_ROS2, DENER_DDS_GROUND);
  go.setpoint_type = DENER_DDS_SETPOINT_FULL_STATE;
  NodePtr g = make(go);
  NodePtr p = make(options(DENER_DDS_ROS2, DENER_DDS_PROXY));
  ASSERT_TRUE(g && p);
  EXPECT_EQ(topic(g.get(), DENER_DDS_TOPIC_SETPOINT, 0), "rt/cf1/cmd_full_state");
  ASSERT_TRUE(wait_matched(g.get(), p.get(), 0));
  dener_dds_setpoint sp{};
  sp.x = 0.1;
  sp.y = 0.2;
  sp.z = 0.3;
  sp.yaw = -1.0;
  sp.vx = 0.4;
  sp.vy = -0.5;
  sp.vz = 0.6;
  ASSERT_EQ(dener_dds_setpoint_publish(g.get(), 0, &sp), DENER_OK);
  dener_dds_setpoint got{};
  ASSERT_TRUE(eventually([&] {
    int32_t f = 0;
    EXPECT_EQ(dener_dds_setpoint_take(p.get(), 0, &got, &f), DENER_OK);
    return f == 1;
  }));
  EXPECT_EQ(got.type, DENER_DDS_SETPOINT_FULL_STATE);
  EXPECT_EQ(got.x, 0.1);
  EXPECT_EQ(got.vz, 0.6);
  EXPECT_NEAR(got.yaw, -1.0, 1e-12);
}

TEST(DdsNative, FleetStatus) {
  NodePtr g = make(options(DENER_DDS_NATIVE, DENER_DDS_GROUND));
  // The proxy knows the drones in another order, and one the station does not fly.
  dener_dds_options po = options(DENER_DDS_NATIVE, DENER_DDS_PROXY);
  const char* const names[] = {"cf3", "cf9", "cf1"};
  po.drone_names = names;
  NodePtr p = make(po);
  ASSERT_TRUE(g && p);
  const int32_t modes[3] = {2, 3, 4};  // cf1 CHASE, cf2 HOLD, cf3 LAND
  int32_t estop = -7, got[3] = {9, 9, 9};
  ASSERT_TRUE(eventually([&] {
    EXPECT_EQ(dener_dds_status_publish(g.get(), 1, modes, 3), DENER_OK) << dener_dds_last_error();
    int32_t f = 0;
    EXPECT_EQ(dener_dds_status_take(p.get(), &estop, got, 3, &f), DENER_OK) << dener_dds_last_error();
    return f == 1;
  }));
  EXPECT_EQ(estop, 1);
  EXPECT_EQ(got[0], 4);   // cf3
  EXPECT_EQ(got[1], -1);  // cf9: not listed
  EXPECT_EQ(got[2], 2);   // cf1
  int32_t fresh = 1;
  EXPECT_EQ(dener_dds_status_take(g.get(), &estop, got, 3, &fresh), DENER_ERR_STATE);
  EXPECT_EQ(dener_dds_status_publish(p.get(), 0, modes, 3), DENER_ERR_STATE);
}

TEST(DdsNodes, SharedDomainSurvivesTheFirstNode) {
  // The first node of the domain creates it; destroying that node must not take the domain
  // (and so the second node) with it.
  NodePtr a = make(options(DENER_DDS_NATIVE, DENER_DDS_GROUND));
  NodePtr b = make(options(DENER_DDS_NATIVE, DENER_DDS_PROXY));
  NodePtr c = make(options(DENER_DDS_NATIVE, DENER_DDS_GROUND));
  ASSERT_TRUE(a && b && c);
  a.reset();
  ASSERT_TRUE(wait_matched(c.get(), b.get(), 0));
  dener_dds_setpoint sp{};
  sp.z = 0.25;
  ASSERT_EQ(dener_dds_setpoint_publish(c.get(), 0, &sp), DENER_OK) << dener_dds_last_error();
  ASSERT_TRUE(eventually([&] {
    dener_dds_setpoint s{};
    int32_t f = 0;
    EXPECT_EQ(dener_dds_setpoint_take(b.get(), 0, &s, &f), DENER_OK) << dener_dds_last_error();
    return f == 1 && s.z == 0.25;
  }));
}

}  // namespace

namespace {

// Every pose published since the last take, oldest first, and nothing lost behind a burst:
// DENER_DDS_POSE_HISTORY samples fit between two takes, cap bounds each call, the rest stays.
TEST_P(DdsModes, PoseTakeAllKeepsEverySampleInOrder) {
  const int32_t mode = GetParam();
  NodePtr g = make(options(mode, DENER_DDS_GROUND));
  NodePtr p = make(options(mode, DENER_DDS_PROXY));
  ASSERT_TRUE(g && p);
  ASSERT_TRUE(wait_matched(g.get(), p.get(), 0));
  constexpr int kBurst = 20;  // below the history, above anything a single-sample reader keeps
  for (int k = 0; k < kBurst; ++k) {
    dener_dds_pose pose{};
    pose.x = k;  // which sample it was
    pose.y = k % 2 ? std::numeric_limits<double>::quiet_NaN() : 0.5;  // bad and good in turn
    pose.z = 0.5;
    ASSERT_EQ(dener_dds_pose_publish(p.get(), 0, &pose), DENER_OK) << dener_dds_last_error();
  }
  std::vector<double> seen;
  ASSERT_TRUE(eventually([&] {
    dener_dds_pose batch[7];
    size_t n = 0;
    EXPECT_EQ(dener_dds_pose_take_all(g.get(), 0, batch, 7, &n), DENER_OK) << dener_dds_last_error();
    EXPECT_LE(n, 7u);
    for (size_t i = 0; i < n; ++i) seen.push_back(batch[i].x);
    return seen.size() >= static_cast<size_t>(kBurst);
  }));
  ASSERT_EQ(seen.size(), static_cast<size_t>(kBurst));
  for (int k = 0; k < kBurst; ++k) EXPECT_EQ(seen[static_cast<size_t>(k)], k);
  size_t n = 99;
  ASSERT_EQ(dener_dds_pose_take_all(g.get(), 0, nullptr, 0, &n), DENER_OK);
  EXPECT_EQ(n, 0u);
  dener_dds_pose one{};
  n = 99;
  EXPECT_EQ(dener_dds_pose_take_all(g.get(), 0, nullptr, 1, &n), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(n, 99u);  // untouched on error
  EXPECT_EQ(dener_dds_pose_take_all(g.get(), 0, &one, 1, nullptr), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(dener_dds_pose_take_all(g.get(), 3, &one, 1, &n), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(dener_dds_pose_take_all(p.get(), 0, &one, 1, &n), DENER_ERR_STATE);  // a proxy reads no poses
}

// A caller compiled against 0.2's dds.h (struct_size ends before `security`) gets an unsecured
// node; a security folder that does not exist, or lacks a file, is refused before any DDS.
TEST(DdsSecurity, OptionsAndMissingFiles) {
  dener_dds_options o = options(DENER_DDS_NATIVE, DENER_DDS_GROUND);
  const size_t v02 = offsetof(dener_dds_options, security);
  dener_dds_options old = o;
  old.struct_size = static_cast<uint32_t>(v02);
  old.security = "/no/such/enclave";  // beyond the caller's struct: never read
  NodePtr n = make(old);
  EXPECT_TRUE(n);
  n.reset();
  dener_dds_options def;
  ASSERT_EQ(dener_dds_options_default(&def, v02), DENER_OK);
  EXPECT_EQ(def.struct_size, v02);

  dener_dds_node* out = nullptr;
  o.security = "/no/such/enclave";
  EXPECT_EQ(dener_dds_node_create(&o, &out), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(dener_dds_last_error()).find("'/no/such/enclave' is not a folder"), std::string::npos)
      << dener_dds_last_error();
  EXPECT_EQ(out, nullptr);
  o.security = "";
  EXPECT_EQ(dener_dds_node_create(&o, &out), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(dener_dds_last_error()).find("security"), std::string::npos);
  char dir[] = "/tmp/dener-enclave-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  o.security = dir;
  EXPECT_EQ(dener_dds_node_create(&o, &out), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(dener_dds_last_error()).find("identity_ca.cert.pem' is missing"), std::string::npos)
      << dener_dds_last_error();
  rmdir(dir);
}

}  // namespace

namespace {

// ----- mocap poses: one NamedPoseArray topic for every drone (pose_source) ------------------

dener_dds_options mocap_options(int32_t role, const char* topic = nullptr) {
  dener_dds_options o = options(DENER_DDS_ROS2, role);
  o.pose_source = DENER_DDS_POSES_MOCAP;
  o.mocap_topic = topic;
  return o;
}

bool wait_pose_peers(dener_dds_node* ground, dener_dds_node* proxy) {
  return eventually([&] {
    int32_t g = 0, p = 0;
    dener_dds_node_matched_get(ground, 0, nullptr, &g);
    dener_dds_node_matched_get(proxy, 0, nullptr, &p);
    return g > 0 && p > 0;
  });
}

// Every pose of drone `drone` that arrives within `wait_s` (at least `want` of them, else
// whatever came by then).
std::vector<dener_dds_pose> take_poses(dener_dds_node* g, int32_t drone, size_t want, double wait_s = 5.0) {
  std::vector<dener_dds_pose> got;
  const int tries = static_cast<int>(wait_s / 0.01);
  for (int i = 0; i < tries && got.size() < want; ++i) {
    dener_dds_pose batch[DENER_DDS_POSE_HISTORY];
    size_t n = 0;
    EXPECT_EQ(dener_dds_pose_take_all(g, drone, batch, DENER_DDS_POSE_HISTORY, &n), DENER_OK) << dener_dds_last_error();
    got.insert(got.end(), batch, batch + n);
    if (got.size() < want) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return got;
}

TEST(DdsMocap, OptionsAndTopics) {
  dener_dds_options o;
  ASSERT_EQ(dener_dds_options_default(&o, sizeof o), DENER_OK);
  EXPECT_EQ(o.pose_source, DENER_DDS_POSES_PER_DRONE);
  EXPECT_EQ(o.mocap_topic, nullptr);

  // Native mode has no NamedPoseArray.
  dener_dds_options bad = mocap_options(DENER_DDS_GROUND);
  bad.mode = DENER_DDS_NATIVE;
  dener_dds_node* n = nullptr;
  EXPECT_EQ(dener_dds_node_create(&bad, &n), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(dener_dds_last_error()).find("pose_source = mocap needs mode = ros2"), std::string::npos)
      << dener_dds_last_error();
  EXPECT_EQ(n, nullptr);
  bad = mocap_options(DENER_DDS_GROUND);
  bad.pose_source = 2;
  EXPECT_EQ(dener_dds_node_create(&bad, &n), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(dener_dds_last_error()).find("pose_source"), std::string::npos) << dener_dds_last_error();
  for (const char* topic : {"", "/", "/a//b", "/a/", "/9poses", "/po ses", "/poses~"}) {
    bad = mocap_options(DENER_DDS_GROUND, topic);
    EXPECT_EQ(dener_dds_node_create(&bad, &n), DENER_ERR_INVALID_ARGUMENT) << topic;
    EXPECT_NE(std::string(dener_dds_last_error()).find("mocap_topic"), std::string::npos) << dener_dds_last_error();
  }
  // clock_source ros needs the ROS 2 wire too (/clock), and is one of the two values.
  bad = options(DENER_DDS_NATIVE, DENER_DDS_GROUND);
  bad.clock_source = DENER_DDS_CLOCK_ROS;
  EXPECT_EQ(dener_dds_node_create(&bad, &n), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(dener_dds_last_error()).find("clock_source = ros needs mode = ros2"), std::string::npos)
      << dener_dds_last_error();
  bad.mode = DENER_DDS_ROS2;
  bad.clock_source = 2;
  EXPECT_EQ(dener_dds_node_create(&bad, &n), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(dener_dds_last_error()).find("clock_source"), std::string::npos) << dener_dds_last_error();
  // A caller compiled against 0.2's dds.h never reaches pose_source: per-drone poses.
  dener_dds_options old = options(DENER_DDS_NATIVE, DENER_DDS_GROUND);
  old.struct_size = static_cast<uint32_t>(offsetof(dener_dds_options, security));
  old.pose_source = DENER_DDS_POSES_MOCAP;  // beyond the caller's struct: never read
  NodePtr legacy = make(old);
  ASSERT_TRUE(legacy);
  EXPECT_EQ(topic(legacy.get(), DENER_DDS_TOPIC_POSE, 1), "dener/cf2/pose");
  legacy.reset();

  NodePtr g = make(mocap_options(DENER_DDS_GROUND));
  ASSERT_TRUE(g);
  for (int32_t i = 0; i < 3; ++i) EXPECT_EQ(topic(g.get(), DENER_DDS_TOPIC_POSE, i), "rt/poses");
  EXPECT_EQ(topic(g.get(), DENER_DDS_TOPIC_SETPOINT, 1), "rt/cf2/cmd_position");
  g.reset();
  NodePtr lab = make(mocap_options(DENER_DDS_PROXY, "/lab_2/poses"));
  ASSERT_TRUE(lab);
  EXPECT_EQ(topic(lab.get(), DENER_DDS_TOPIC_POSE, 2), "rt/lab_2/poses");
  lab.reset();
  NodePtr relative = make(mocap_options(DENER_DDS_GROUND, "mocap"));
  ASSERT_TRUE(relative);
  EXPECT_EQ(topic(relative.get(), DENER_DDS_TOPIC_POSE, 0), "rt/mocap");
}

// Bodies by name: a drone's own, exactly; other names ignored; a drone left out gets nothing;
// values as sent (NaN included: rejecting it is the controller's job), stamped with the header.
TEST(DdsMocap, BodiesGoToTheDronesNamed) {
  NodePtr g = make(mocap_options(DENER_DDS_GROUND));
  NodePtr p = make(mocap_options(DENER_DDS_PROXY));
  ASSERT_TRUE(g && p);
  ASSERT_TRUE(wait_pose_peers(g.get(), p.get()));

  constexpr double kStamp = 1700000000.25;
  const char* const names[] = {"cf10", "cf2", "CF1", "cf1", "cf"};
  dener_dds_pose poses[5] = {};
  for (int k = 0; k < 5; ++k) {
    poses[k].x = 10.0 + k;
    poses[k].y = -1.0;
    poses[k].z = 0.5;
  }
  poses[1].yaw = 1.0;
  poses[3].x = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(dener_dds_mocap_publish(p.get(), names, poses, 5, kStamp), DENER_OK) << dener_dds_last_error();

  const std::vector<dener_dds_pose> cf2 = take_poses(g.get(), 1, 1);
  ASSERT_EQ(cf2.size(), 1u);
  EXPECT_EQ(cf2[0].x, 11.0);
  EXPECT_EQ(cf2[0].y, -1.0);
  EXPECT_EQ(cf2[0].z, 0.5);
  EXPECT_NEAR(cf2[0].yaw, 1.0, 1e-12);
  EXPECT_EQ(cf2[0].stamp, kStamp);
  EXPECT_EQ(cf2[0].seq, 0u);
  EXPECT_NEAR(cf2[0].received, dener_dds_clock_monotonic(), 5.0);
  EXPECT_NEAR(cf2[0].age, dener_dds_clock_realtime() - kStamp, 5.0);
  const std::vector<dener_dds_pose> cf1 = take_poses(g.get(), 0, 1);
  ASSERT_EQ(cf1.size(), 1u) << "only the body named exactly cf1 (not cf10, CF1 or cf) is cf1's";
  EXPECT_TRUE(std::isnan(cf1[0].x));
  EXPECT_TRUE(take_poses(g.get(), 2, 1, 0.2).empty()) << "cf3 was not in the frame";
  EXPECT_TRUE(take_poses(g.get(), 0, 1, 0.2).empty());

  // A frame naming a drone twice gives it both, in order; dener_dds_pose_publish on a mocap
  // proxy is a frame of that drone alone; an empty frame gives nothing.
  const char* const twice[] = {"cf3", "cf3"};
  poses[0].x = 1.0;
  poses[1].x = 2.0;
  ASSERT_EQ(dener_dds_mocap_publish(p.get(), twice, poses, 2, 0.0), DENER_OK) << dener_dds_last_error();
  ASSERT_EQ(dener_dds_mocap_publish(p.get(), nullptr, nullptr, 0, 0.0), DENER_OK) << dener_dds_last_error();
  dener_dds_pose one{};
  one.x = 3.0;
  one.stamp = kStamp;
  ASSERT_EQ(dener_dds_pose_publish(p.get(), 2, &one), DENER_OK) << dener_dds_last_error();
  const std::vector<dener_dds_pose> cf3 = take_poses(g.get(), 2, 3);
  ASSERT_EQ(cf3.size(), 3u);
  EXPECT_EQ(cf3[0].x, 1.0);
  EXPECT_EQ(cf3[1].x, 2.0);
  EXPECT_EQ(cf3[2].x, 3.0);
  EXPECT_EQ(cf3[2].stamp, kStamp);
  EXPECT_NEAR(cf3[0].stamp, dener_dds_clock_realtime(), 5.0);  // stamp 0: now
  dener_dds_pose newest{};
  int32_t fresh = 1;
  ASSERT_EQ(dener_dds_pose_take(g.get(), 0, &newest, &fresh), DENER_OK);
  EXPECT_EQ(fresh, 0);
}

// Each drone keeps its last DENER_DDS_POSE_HISTORY poses between two takes, oldest first, as
// the per-drone readers do; another drone's flood does not push them out.
TEST(DdsMocap, HistoryPerDrone) {
  NodePtr g = make(mocap_options(DENER_DDS_GROUND));
  NodePtr p = make(mocap_options(DENER_DDS_PROXY));
  ASSERT_TRUE(g && p);
  ASSERT_TRUE(wait_pose_peers(g.get(), p.get()));
  constexpr int kFrames = 40;
  for (int k = 0; k < kFrames; ++k) {
    // Between two takes: the reader holds 32 frames, so take after each 20.
    const char* const names[] = {"cf1", "cf2", "cf2"};
    dener_dds_pose poses[3] = {};
    poses[0].x = k;
    poses[1].x = 100 + k;
    poses[2].x = 200 + k;
    ASSERT_EQ(dener_dds_mocap_publish(p.get(), names, poses, k % 2 ? 3 : 1, 0.0), DENER_OK);
    if (k % 20 == 19) {
      // Draining for cf3 (in no frame) moves the frames into cf1's and cf2's queues.
      EXPECT_TRUE(take_poses(g.get(), 2, 1, 0.3).empty());
    }
  }
  const std::vector<dener_dds_pose> cf1 = take_poses(g.get(), 0, 32);
  ASSERT_EQ(cf1.size(), 32u);
  for (size_t i = 0; i < cf1.size(); ++i) EXPECT_EQ(cf1[i].x, static_cast<double>(kFrames - 32 + static_cast<int>(i)));
  // cf2: two bodies (100 + k, 200 + k) in each odd frame k, 40 of them: the last 32, oldest
  // first, are those of frames 9 .. 39.
  const std::vector<dener_dds_pose> cf2 = take_poses(g.get(), 1, 32);
  ASSERT_EQ(cf2.size(), 32u);
  EXPECT_EQ(cf2.front().x, 109.0);
  EXPECT_EQ(cf2[1].x, 209.0);
  EXPECT_EQ(cf2.back().x, 239.0);
}

TEST(DdsMocap, PublishErrors) {
  NodePtr g = make(mocap_options(DENER_DDS_GROUND));
  NodePtr p = make(mocap_options(DENER_DDS_PROXY));
  NodePtr per_drone = make(options(DENER_DDS_ROS2, DENER_DDS_PROXY));
  ASSERT_TRUE(g && p && per_drone);
  const char* const names[] = {"cf1", "body_7"};
  const dener_dds_pose poses[2] = {};
  EXPECT_EQ(dener_dds_mocap_publish(g.get(), names, poses, 2, 0.0), DENER_ERR_STATE);
  EXPECT_EQ(dener_dds_mocap_publish(per_drone.get(), names, poses, 2, 0.0), DENER_ERR_STATE);
  EXPECT_NE(std::string(dener_dds_last_error()).find("pose_source"), std::string::npos) << dener_dds_last_error();
  EXPECT_EQ(dener_dds_mocap_publish(nullptr, names, poses, 2, 0.0), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(dener_dds_mocap_publish(p.get(), nullptr, poses, 2, 0.0), DENER_ERR_NULL_POINTER);
  EXPECT_EQ(dener_dds_mocap_publish(p.get(), names, nullptr, 2, 0.0), DENER_ERR_NULL_POINTER);
  const char* const null_name[] = {"cf1", nullptr};
  EXPECT_EQ(dener_dds_mocap_publish(p.get(), null_name, poses, 2, 0.0), DENER_ERR_NULL_POINTER);
  EXPECT_NE(std::string(dener_dds_last_error()).find("names[1]"), std::string::npos) << dener_dds_last_error();
  const char* const empty[] = {"", "cf1"};
  EXPECT_EQ(dener_dds_mocap_publish(p.get(), empty, poses, 2, 0.0), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(dener_dds_last_error()).find("names[0]"), std::string::npos) << dener_dds_last_error();
  const char* const control[] = {"cf1", "cf\n2"};
  EXPECT_EQ(dener_dds_mocap_publish(p.get(), control, poses, 2, 0.0), DENER_ERR_INVALID_ARGUMENT);
  const std::string long_name(256, 'b');
  const char* const too_long[] = {long_name.c_str()};
  EXPECT_EQ(dener_dds_mocap_publish(p.get(), too_long, poses, 1, 0.0), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(dener_dds_mocap_publish(p.get(), names, poses, 65536, 0.0), DENER_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(dener_dds_mocap_publish(p.get(), names, poses, 2, 0.0), DENER_OK) << dener_dds_last_error();
  // The ground station of mocap poses still refuses the proxy's calls, and the other way round.
  dener_dds_pose pose{};
  int32_t fresh = 0;
  EXPECT_EQ(dener_dds_pose_publish(g.get(), 0, &pose), DENER_ERR_STATE);
  EXPECT_EQ(dener_dds_pose_take(p.get(), 0, &pose, &fresh), DENER_ERR_STATE);
}

}  // namespace
