// fuzz_dds_samples: the samples libdener_dds receives, from their CDR bytes on. The input is a
// type selector byte, then a serialized payload as it comes off the wire (the 4-byte
// encapsulation header: CDR or XCDR2, big or little endian; then the data). It goes through
// Cyclone's own receive path without a participant (dds_stream_normalize_data checks and
// byte-swaps the bytes, dds_stream_read builds the sample), then through the node's
// conversions (frontends/dds/src/decode.hpp: pose_from_wire, setpoint_from_wire,
// estop_engaged, status_modes, mocap_poses, clock_from_wire), and a pose on through what
// `dener deploy` does with it (dener_deploy_pose_set, dener_deploy_tick on a tiny policy's
// controller).
// Types: native Pose, Setpoint, EmergencyStop, FleetStatus; ROS 2 PoseStamped,
// crazyflie_interfaces Position and FullState, std_msgs Bool, motion_capture_tracking
// NamedPoseArray, rosgraph_msgs Clock (selectors 8 and 9).
// Asserts: no memory error or UB anywhere on the way; a fleet status gives each drone -1 or a
// mode the status lists; a tick after any received pose gives finite setpoints inside the
// geofence; the publish side's stamp conversion of a received stamp stays in range.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsrt/endian.h>

#include <algorithm>
#include <cstring>

#include <cstdlib>
#include <string>
#include <vector>

#include "decode.hpp"
#include "fuzz_common.hpp"

using namespace dener_fuzz;

namespace {

dener_policy* g_policy = nullptr;
dener_deploy_config g_cfg{};

// Cyclone's receive path for one serialized sample: header, normalize (validates), read.
// Returns the sample (free with free_sample) or nullptr for bytes Cyclone refuses.
void* decode(const dds_topic_descriptor_t& desc, const uint8_t* bytes, size_t n) {
  if (n < 4 || n > (1u << 20)) return nullptr;
  const uint32_t id = (static_cast<uint32_t>(bytes[0]) << 8) | bytes[1];
  bool little = false;
  uint32_t xcdr = 0;
  switch (id) {
    case 0x0000: xcdr = DDS_DATA_REPRESENTATION_XCDR1; break;
    case 0x0001: xcdr = DDS_DATA_REPRESENTATION_XCDR1; little = true; break;
    case 0x0006: xcdr = DDS_DATA_REPRESENTATION_XCDR2; break;
    case 0x0007: xcdr = DDS_DATA_REPRESENTATION_XCDR2; little = true; break;
    default: return nullptr;
  }
  const uint32_t size = static_cast<uint32_t>(n - 4);
  // Cyclone's serdata buffers are 8-aligned; so is this one.
  static std::vector<uint64_t> buf;
  buf.assign(size / 8 + 1, 0);
  std::memcpy(buf.data(), bytes + 4, size);
  char* data = reinterpret_cast<char*>(buf.data());
  uint32_t off = 0;
  const bool bswap = little != (DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN);
  if (dds_stream_normalize_data(data, &off, size, bswap, xcdr, desc.m_ops) == nullptr) return nullptr;
  void* sample = std::calloc(1, desc.m_size);
  dds_istream_t is{};
  dds_istream_init(&is, size, data, xcdr);
  dds_stream_read(&is, static_cast<char*>(sample), desc.m_ops);
  dds_istream_fini(&is);
  return sample;
}

void free_sample(const dds_topic_descriptor_t& desc, void* sample) {
  dds_stream_free_sample(sample, desc.m_ops);
  std::free(sample);
}

// What `dener deploy` does with a received pose (frontends/cli/deploy.cpp take_pose): the
// measurement time from the receive time and the age, then the controller; then one tick.
void fly(const dener_dds_pose& p) {
  constexpr double kNow = 100.0;            // the monotonic clock at take
  constexpr double kRealtime = 1.8e9;       // the realtime clock at take
  const double age = kRealtime - p.stamp;
  dener_deploy* d = nullptr;
  must(dener_deploy_create(g_policy, &g_cfg, &d), "dener_deploy_create");
  dener_deploy_pose dp{};
  dp.t = std::min(kNow - (std::isfinite(age) ? std::max(age, 0.0) : 0.0), kNow);
  dp.x = p.x;
  dp.y = p.y;
  dp.z = p.z;
  dp.yaw = p.yaw;
  int32_t np = 0, ne = 0;
  must(dener_deploy_counts_get(d, &np, &ne, nullptr), "dener_deploy_counts_get");
  for (int32_t i = 0; i < np + ne; ++i) (void)dener_deploy_pose_set(d, i, &dp);
  must(dener_deploy_takeoff(d), "dener_deploy_takeoff");
  std::vector<dener_deploy_setpoint> sp(static_cast<size_t>(np));
  for (int k = 0; k < 3; ++k) {
    if (dener_deploy_tick(d, kNow + 0.05 * k, sp.data(), sp.size()) != DENER_OK) continue;
    for (const dener_deploy_setpoint& s : sp) {
      for (double v : {s.x, s.y, s.z, s.vx, s.vy}) require_finite(v, "a received pose led to a non-finite setpoint");
      if (s.mode == DENER_DEPLOY_WAITING || s.mode == DENER_DEPLOY_LANDED) continue;
      const double xyz[3] = {s.x, s.y, s.z};
      for (int a = 0; a < 3; ++a)
        if (xyz[a] < g_cfg.fence_min[a] || xyz[a] > g_cfg.fence_max[a])
          finding("a received pose led to a setpoint outside the geofence");
    }
  }
  dener_deploy_destroy(d);
}

void stamp_round_trip(double stamp) {
  if (!std::isfinite(stamp)) return;
  const int64_t ns = dener_dds::seconds_to_ns(stamp);
  (void)dener_dds::ros_time(ns);
}

template <class T, class F>
void with_sample(const dds_topic_descriptor_t& desc, const uint8_t* p, size_t n, F&& f) {
  void* s = decode(desc, p, n);
  if (s == nullptr) return;
  f(*static_cast<const T*>(s));
  free_sample(desc, s);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  must(dener_policy_load(tiny_policy_path().c_str(), &g_policy), "dener_policy_load (tiny policy)");
  g_cfg.struct_size = sizeof g_cfg;
  must(dener_policy_deploy_config_get(g_policy, &g_cfg), "dener_policy_deploy_config_get");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t* p = data + 1;
  const size_t n = size - 1;
  switch (data[0] % 10) {
    case 0:
      with_sample<dener_msg_Pose>(dener_msg_Pose_desc, p, n, [](const dener_msg_Pose& m) {
        const dener_dds_pose pose = dener_dds::pose_from_wire(m);
        stamp_round_trip(pose.stamp);
        fly(pose);
      });
      break;
    case 1:
      with_sample<geometry_msgs_msg_dds__PoseStamped_>(
          geometry_msgs_msg_dds__PoseStamped__desc, p, n, [](const geometry_msgs_msg_dds__PoseStamped_& m) {
            const dener_dds_pose pose = dener_dds::pose_from_wire(m);
            stamp_round_trip(pose.stamp);
            fly(pose);
          });
      break;
    case 2:
      with_sample<dener_msg_Setpoint>(dener_msg_Setpoint_desc, p, n, [](const dener_msg_Setpoint& m) {
        stamp_round_trip(dener_dds::setpoint_from_wire(m).stamp);
      });
      break;
    case 3:
      with_sample<crazyflie_interfaces_msg_dds__Position_>(
          crazyflie_interfaces_msg_dds__Position__desc, p, n, [](const crazyflie_interfaces_msg_dds__Position_& m) {
            const dener_dds_setpoint sp = dener_dds::setpoint_from_wire(m);
            if (std::isfinite(m.yaw) && !std::isfinite(sp.yaw)) finding("a finite Position yaw became non-finite");
            stamp_round_trip(sp.stamp);
          });
      break;
    case 4:
      with_sample<crazyflie_interfaces_msg_dds__FullState_>(
          crazyflie_interfaces_msg_dds__FullState__desc, p, n, [](const crazyflie_interfaces_msg_dds__FullState_& m) {
            stamp_round_trip(dener_dds::setpoint_from_wire(m).stamp);
          });
      break;
    case 5:
      with_sample<dener_msg_EmergencyStop>(dener_msg_EmergencyStop_desc, p, n, [](const dener_msg_EmergencyStop& m) {
        (void)dener_dds::estop_engaged(m);
      });
      break;
    case 6:
      with_sample<std_msgs_msg_dds__Bool_>(std_msgs_msg_dds__Bool__desc, p, n, [](const std_msgs_msg_dds__Bool_& m) {
        (void)dener_dds::estop_engaged(m);
      });
      break;
    case 8:
      with_sample<motion_capture_tracking_interfaces_msg_dds__NamedPoseArray_>(
          motion_capture_tracking_interfaces_msg_dds__NamedPoseArray__desc, p, n,
          [](const motion_capture_tracking_interfaces_msg_dds__NamedPoseArray_& m) {
            // Bodies named cf1 and cf2 are drones 0 and 1 (as a ground node's drone_index_).
            const auto drone_of = [](const char* name) -> int32_t {
              return std::strcmp(name, "cf1") == 0 ? 0 : std::strcmp(name, "cf2") == 0 ? 1 : -1;
            };
            int budget = 4;  // fly at most a few of them (each makes a controller)
            dener_dds::mocap_poses(m, drone_of, [&](int32_t drone, const dener_dds_pose& pose) {
              if (drone != 0 && drone != 1) finding("mocap_poses gave a drone no body was named as");
              stamp_round_trip(pose.stamp);
              if (budget-- > 0) fly(pose);
            });
          });
      break;
    case 9:
      with_sample<rosgraph_msgs_msg_dds__Clock_>(
          rosgraph_msgs_msg_dds__Clock__desc, p, n, [](const rosgraph_msgs_msg_dds__Clock_& m) {
            // The node's time: its ns, then as seconds (dener_dds_node_clock_get, pose ages).
            const int64_t ns = dener_dds::clock_from_wire(m);
            const double s = dener_dds::ros_seconds(dener_dds::ros_time(ns));
            require_finite(s, "a received /clock gave a non-finite time");
            if (ns < 0 && m.clock.sec >= 0) finding("a non-negative /clock became negative");
          });
      break;
    default:
      with_sample<dener_msg_FleetStatus>(dener_msg_FleetStatus_desc, p, n, [](const dener_msg_FleetStatus& m) {
        static const std::string names[3] = {"cf1", "cf2", ""};
        int32_t modes[3];
        dener_dds::status_modes(m, 3, [](size_t i) -> const std::string& { return names[i]; }, modes);
        for (int i = 0; i < 3; ++i) {
          if (modes[i] == -1) continue;
          bool listed = false;
          for (uint32_t k = 0; k < m.drones._length; ++k) listed = listed || m.drones._buffer[k].mode == modes[i];
          if (!listed) finding("status_modes gave a mode the fleet status does not list");
        }
      });
      break;
  }
  return 0;
}
