// dener_dds_options described once: DENER_DDS_OPTIONS_FIELDS (the columns are
// dener/boundary/field.hpp's). From it come the defaults (dener_dds_options_default), the checks
// of each field and their messages (validate), and the reflection (dener_dds_options_field_count /
// _field_info_get); the build fails if a member of dds.h's struct is missing from it, has another
// type or another place (options.cpp). The fields' meaning is documented at dener_dds_options in
// dds.h. Rules the table cannot state stay in validate, after its checks: drone_names against
// n_drones, each name's characters and their distinctness, frame_id's characters, config "",
// security "", pose_source mocap, clock_source ros, ros_node_name and services against mode, mocap_topic's
// and ros_node_name's syntax.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <dener/dds.h>

#include "dener/boundary/field.hpp"
#include "dener/boundary/field_reflect.hpp"

namespace dener_dds {

using dener::boundary::kNoNames;
using dener::boundary::String;
using dener::boundary::StringList;

enum class Mode : int32_t { native = 0, ros2 = 1 };
enum class Role : int32_t { ground = 0, proxy = 1 };
enum class SetpointType : int32_t { position = 0, full_state = 1 };
enum class PoseSource : int32_t { per_drone = 0, mocap = 1 };
enum class ClockSource : int32_t { system = 0, ros = 1 };
enum class Services : int32_t { none = 0, crazyswarm2 = 1 };

// The enums' names by value (the CLI's --mode and --setpoint words).
inline constexpr const char* kModeNames[] = {"native", "ros2"};
inline constexpr const char* kRoleNames[] = {"ground", "proxy"};
inline constexpr const char* kSetpointTypeNames[] = {"position", "full_state"};
inline constexpr const char* kPoseSourceNames[] = {"per_drone", "mocap"};
inline constexpr const char* kClockSourceNames[] = {"system", "ros"};
inline constexpr const char* kServicesNames[] = {"none", "crazyswarm2"};

static_assert(static_cast<int>(Mode::ros2) == DENER_DDS_ROS2 && static_cast<int>(Role::proxy) == DENER_DDS_PROXY &&
                  static_cast<int>(SetpointType::full_state) == DENER_DDS_SETPOINT_FULL_STATE &&
                  static_cast<int>(PoseSource::mocap) == DENER_DDS_POSES_MOCAP &&
                  static_cast<int>(ClockSource::ros) == DENER_DDS_CLOCK_ROS &&
                  static_cast<int>(Services::crazyswarm2) == DENER_DDS_SERVICES_CRAZYSWARM2,
              "the enums of the options table and dds.h differ");

// 232: the largest domain whose ports fit Cyclone's default port mapping (7400 + 250 d).
inline constexpr uint32_t kMaxDomainId = 232;
inline constexpr int32_t kMaxDrones = 1024;
inline constexpr int32_t kMaxNameBytes = 63;     // a drone's name becomes part of topic names
inline constexpr int32_t kMaxFrameIdBytes = 255;
inline constexpr int32_t kMaxPathBytes = 4095;  // PATH_MAX less the NUL
inline constexpr int32_t kMaxTopicBytes = 255;   // a ROS 2 topic name (mocap_topic)
inline constexpr int32_t kMaxNodeNameBytes = 255;  // a ROS 2 node name (rmw_validate_node_name)

// clang-format off
#define DENER_DDS_OPTIONS_FIELDS(X) \
  X(Mode, mode, Mode::native, 0, 0, closed, kModeNames, "native: dener's own IDL; ros2: rmw_cyclonedds names and types (Crazyswarm2)") \
  X(Role, role, Role::ground, 0, 0, closed, kRoleNames, "ground: writes setpoints, reads poses; proxy: reads setpoints, writes poses") \
  X(SetpointType, setpoint_type, SetpointType::position, 0, 0, closed, kSetpointTypeNames, "ros2 ground stations: the setpoint topic written (cmd_position or cmd_full_state)") \
  X(uint32_t, domain_id, 0u, 0, kMaxDomainId, closed, kNoNames, "DDS domain (ROS_DOMAIN_ID)") \
  X(String, config, nullptr, 0, 0, any, kNoNames, "Cyclone DDS configuration, XML or file:// URIs; NULL: CYCLONEDDS_URI, else Cyclone's defaults") \
  X(StringList, drone_names, nullptr, 1, kMaxNameBytes, closed, kNoNames, "n_drones distinct names, [A-Za-z][A-Za-z0-9_]* (they become topic names)") \
  X(int32_t, n_drones, 0, 1, kMaxDrones, closed, kNoNames, "the number of drone_names (must be set)") \
  X(String, frame_id, nullptr, 0, kMaxFrameIdBytes, closed, kNoNames, "ros2: header.frame_id of what this node writes (printable ASCII); NULL: \"world\"") \
  X(String, security, nullptr, 0, kMaxPathBytes, closed, kNoNames, "DDS Security: this node's enclave folder (SROS2 layout); NULL: unsecured") \
  X(PoseSource, pose_source, PoseSource::per_drone, 0, 0, closed, kPoseSourceNames, "per_drone: a pose topic per drone; mocap (ros2): one NamedPoseArray of every body (motion_capture_tracking)") \
  X(String, mocap_topic, nullptr, 1, kMaxTopicBytes, closed, kNoNames, "mocap: the ROS 2 topic of the NamedPoseArray; NULL: \"/poses\"") \
  X(ClockSource, clock_source, ClockSource::system, 0, 0, closed, kClockSourceNames, "system: stamps on the realtime clock; ros (ros2): simulated time from /clock (rosgraph_msgs/Clock)") \
  X(String, ros_node_name, nullptr, 1, kMaxNodeNameBytes, closed, kNoNames, "ros2: the ROS 2 node this participant shows as (ros_discovery_info, ros2 node list); NULL: none") \
  X(Services, services, Services::none, 0, 0, closed, kServicesNames, "none; crazyswarm2 (ros2): Crazyswarm2's /all/ takeoff, land, notify_setpoints_stop and emergency services (ground: client, proxy: server)")
// clang-format on

// The table's values as C++ members with their defaults.
struct OptionValues {
  DENER_DDS_OPTIONS_FIELDS(DENER_FIELD_MEMBER)
};

dener_dds_options default_options();
// The options the caller's struct_size covers, the rest from the defaults (not yet validated).
dener_dds_options read_options(const dener_dds_options* in);
// The table's checks, then the rules between fields; throws naming the first offending field.
void validate(const dener_dds_options& o);
// The reflection of the table (static; built on first use).
const dener::boundary::ReflectedTable& options_reflection();

// A bounded C string: at most max bytes before the NUL, printable ASCII.
void check_text(const char* s, size_t max, const char* what);

// The DDS topic of a mocap_topic (NULL: "/poses"): "rt" + the fully qualified ROS 2 name.
std::string mocap_dds_topic(const char* ros_topic);

}  // namespace dener_dds
