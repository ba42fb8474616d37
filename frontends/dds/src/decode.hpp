// Received samples (already deserialized by Cyclone) as the C ABI's structs: what
// Node::take_pose / take_setpoint / take_estop / take_status deliver. Apart from the node so
// that tests/fuzz/fuzz_dds_samples.cpp can decode CDR bytes and run them through the same
// conversions without a DDS participant. Internal: not part of dds.h.
#pragma once

#include <dener/dds.h>

#include <cstddef>
#include <cstdint>

#include "dener_native.h"
#include "dener_ros2.h"
#include "wire.hpp"

namespace dener_dds {

// A native pose (dener_msg_Pose): values as sent, stamp from nanoseconds; received and age are
// the caller's (take time).
inline dener_dds_pose pose_from_wire(const dener_msg_Pose& m) {
  dener_dds_pose p{};
  p.x = m.x;
  p.y = m.y;
  p.z = m.z;
  p.yaw = m.yaw;
  p.stamp = 1e-9 * static_cast<double>(m.stamp_ns);
  p.seq = m.seq;
  return p;
}

// A ROS 2 geometry_msgs/Pose with the stamp of its message's header: the yaw from the
// quaternion.
inline dener_dds_pose pose_from_wire(const geometry_msgs_msg_dds__Pose_& m, double stamp) {
  dener_dds_pose p{};
  p.x = m.position.x;
  p.y = m.position.y;
  p.z = m.position.z;
  p.yaw = quaternion_yaw(m.orientation);
  p.stamp = stamp;
  p.seq = 0;
  return p;
}

// A ROS 2 geometry_msgs/PoseStamped: the yaw from the quaternion, the stamp from the header.
inline dener_dds_pose pose_from_wire(const geometry_msgs_msg_dds__PoseStamped_& m) {
  return pose_from_wire(m.pose, ros_seconds(m.header.stamp));
}

// A motion_capture_tracking NamedPoseArray: f(drone, pose) for each body, in the message's
// order, whose name is a drone's (drone_of(name) >= 0: that drone's index), each stamped with
// the header's stamp; bodies of other names are skipped. A NULL name on the wire counts as "".
template <class DroneOf, class F>
void mocap_poses(const motion_capture_tracking_interfaces_msg_dds__NamedPoseArray_& m, DroneOf&& drone_of, F&& f) {
  const double stamp = ros_seconds(m.header.stamp);
  for (uint32_t k = 0; k < m.poses._length; ++k) {
    const motion_capture_tracking_interfaces_msg_dds__NamedPose_& body = m.poses._buffer[k];
    const int32_t drone = drone_of(body.name ? body.name : "");
    if (drone >= 0) f(drone, pose_from_wire(body.pose, stamp));
  }
}

inline dener_dds_setpoint setpoint_from_wire(const dener_msg_Setpoint& m) {
  dener_dds_setpoint sp{};
  sp.x = m.x;
  sp.y = m.y;
  sp.z = m.z;
  sp.yaw = m.yaw;
  sp.vx = m.vx;
  sp.vy = m.vy;
  sp.vz = m.vz;
  sp.mode = m.mode;
  sp.type = DENER_DDS_SETPOINT_POSITION;
  sp.stamp = 1e-9 * static_cast<double>(m.stamp_ns);
  sp.seq = m.seq;
  return sp;
}

// crazyflie_interfaces/Position: float32 fields, yaw in degrees.
inline dener_dds_setpoint setpoint_from_wire(const crazyflie_interfaces_msg_dds__Position_& m) {
  dener_dds_setpoint sp{};
  sp.x = m.x;
  sp.y = m.y;
  sp.z = m.z;
  sp.yaw = radians(m.yaw);
  sp.type = DENER_DDS_SETPOINT_POSITION;
  sp.stamp = ros_seconds(m.header.stamp);
  return sp;
}

inline dener_dds_setpoint setpoint_from_wire(const crazyflie_interfaces_msg_dds__FullState_& m) {
  dener_dds_setpoint sp{};
  sp.x = m.pose.position.x;
  sp.y = m.pose.position.y;
  sp.z = m.pose.position.z;
  sp.yaw = quaternion_yaw(m.pose.orientation);
  sp.vx = m.twist.linear.x;
  sp.vy = m.twist.linear.y;
  sp.vz = m.twist.linear.z;
  sp.type = DENER_DDS_SETPOINT_FULL_STATE;
  sp.stamp = ros_seconds(m.header.stamp);
  return sp;
}

// rosgraph_msgs/Clock: the simulated time in nanoseconds (any int32 sec and uint32 nanosec,
// nanosec not checked against 1e9, as rclcpp does not; at most 2^31 s + 4.3 s: no overflow).
inline int64_t clock_from_wire(const rosgraph_msgs_msg_dds__Clock_& m) {
  return static_cast<int64_t>(m.clock.sec) * 1000000000 + static_cast<int64_t>(m.clock.nanosec);
}

inline bool estop_engaged(const dener_msg_EmergencyStop& m) { return m.engaged; }
inline bool estop_engaged(const std_msgs_msg_dds__Bool_& m) { return m.data; }

// A fleet status over this node's drones: modes[i] = the listed mode of the drone named
// name_of(i) (the last entry naming it), -1 if the status does not list it. A NULL name on the
// wire counts as "".
template <class NameOf>
void status_modes(const dener_msg_FleetStatus& m, size_t n_drones, NameOf&& name_of, int32_t* modes) {
  for (size_t i = 0; i < n_drones; ++i) modes[i] = -1;
  for (uint32_t k = 0; k < m.drones._length; ++k) {
    const char* name = m.drones._buffer[k].drone ? m.drones._buffer[k].drone : "";
    for (size_t i = 0; i < n_drones; ++i)
      if (name_of(i) == name) modes[i] = m.drones._buffer[k].mode;
  }
}

}  // namespace dener_dds
