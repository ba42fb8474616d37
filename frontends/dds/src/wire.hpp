// Conversions between the C ABI's structs and the ROS 2 wire's conventions.
#pragma once

#include <cmath>
#include <cstdint>

#include "dener_ros2.h"

namespace dener_dds {

constexpr double kPi = 3.14159265358979323846;

// builtin_interfaces/Time from seconds since the epoch (nanosec always in 0 .. 999999999).
inline builtin_interfaces_msg_dds__Time_ ros_time(int64_t ns) {
  int64_t sec = ns / 1000000000;
  int64_t rem = ns % 1000000000;
  if (rem < 0) {
    rem += 1000000000;
    --sec;
  }
  builtin_interfaces_msg_dds__Time_ t{};
  t.sec = static_cast<int32_t>(sec);
  t.nanosec = static_cast<uint32_t>(rem);
  return t;
}

inline double ros_seconds(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<double>(t.sec) + 1e-9 * static_cast<double>(t.nanosec);
}

// A stamp in seconds (finite) as nanoseconds, saturated to the int64 range. Whole seconds and
// the fraction are converted apart: s * 1e9 in one double would round to a multiple of 256 ns
// at today's epoch times.
inline int64_t seconds_to_ns(double s) {
  if (!(s > -9.2e9)) return INT64_MIN + 1;
  if (!(s < 9.2e9)) return INT64_MAX;
  const double whole = std::floor(s);
  const int64_t frac_ns = static_cast<int64_t>(std::round((s - whole) * 1e9));
  return static_cast<int64_t>(whole) * 1000000000 + frac_ns;
}

// The rotation about z by yaw radians (ROS's geometry_msgs/Quaternion, w last).
inline geometry_msgs_msg_dds__Quaternion_ yaw_quaternion(double yaw) {
  geometry_msgs_msg_dds__Quaternion_ q{};
  q.x = 0.0;
  q.y = 0.0;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

// The yaw (rotation about z, ZYX convention) of a quaternion; NaN in, NaN out.
inline double quaternion_yaw(const geometry_msgs_msg_dds__Quaternion_& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

inline double degrees(double rad) { return rad * (180.0 / kPi); }
inline double radians(double deg) { return deg * (kPi / 180.0); }

}  // namespace dener_dds
