// Crazyswarm2's services as rmw_cyclonedds carries them: which service is which topic and type,
// the identities rmw_cyclonedds puts in the endpoints' user_data, and the conversions between
// dener_dds_service_request and the wire's Duration. Apart from the node (services.cpp) so that
// the tests can check the names and conversions alone. Internal: not part of dds.h.
#pragma once

#include <dener/dds.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "dener_ros2.h"
#include "wire.hpp"

namespace dener_dds {

struct ServiceType {
  const char* name;  // the ROS 2 service: "/all/takeoff"
  const dds_topic_descriptor_t* request;
  const dds_topic_descriptor_t* response;
};

// By dener_dds_service value. The servers are crazyflie_server.cpp's CrazyflieServer:
// create_service("all/takeoff", ...), "all/land", "all/notify_setpoints_stop", "all/emergency"
// (relative names in the root namespace).
inline const ServiceType& service_type(int32_t service) {
  static const ServiceType kTypes[DENER_DDS_SERVICE_COUNT] = {
      {"/all/takeoff", &crazyflie_interfaces_srv_dds__Takeoff_Request__desc,
       &crazyflie_interfaces_srv_dds__Takeoff_Response__desc},
      {"/all/land", &crazyflie_interfaces_srv_dds__Land_Request__desc, &crazyflie_interfaces_srv_dds__Land_Response__desc},
      {"/all/notify_setpoints_stop", &crazyflie_interfaces_srv_dds__NotifySetpointsStop_Request__desc,
       &crazyflie_interfaces_srv_dds__NotifySetpointsStop_Response__desc},
      {"/all/emergency", &std_srvs_srv_dds__Empty_Request__desc, &std_srvs_srv_dds__Empty_Response__desc},
  };
  return kTypes[service];
}

// rmw_cyclonedds's topics of a service /S: "rq" + S + "Request" and "rr" + S + "Reply"
// (rmw_node.cpp make_fqtopic with ROS_SERVICE_REQUESTER_PREFIX / ROS_SERVICE_RESPONSE_PREFIX).
inline std::string request_topic(int32_t service) { return std::string("rq") + service_type(service).name + "Request"; }
inline std::string reply_topic(int32_t service) { return std::string("rr") + service_type(service).name + "Reply"; }

// rmw_cyclonedds's client/service id (rmw_node.cpp get_unique_csid and csid_to_string): the
// first 12 bytes of the participant's GUID, then a counter big-endian; written as hex bytes
// separated by '.', the first in a field of width 2 (space-filled, std::setw), the rest bare.
// It goes in the endpoints' user_data as "clientid=<id>;" or "serviceid=<id>;".
inline std::string service_id_user_data(const uint8_t guid_prefix[12], uint32_t counter, bool server) {
  uint8_t id[16];
  for (int i = 0; i < 12; ++i) id[i] = guid_prefix[i];
  for (int i = 0; i < 4; ++i) id[12 + i] = static_cast<uint8_t>(counter >> (24 - 8 * i));
  char buf[8];
  std::snprintf(buf, sizeof buf, "%2x", id[0]);
  std::string s = buf;
  for (int i = 1; i < 16; ++i) {
    std::snprintf(buf, sizeof buf, ".%x", id[i]);
    s += buf;
  }
  return std::string(server ? "serviceid=" : "clientid=") + s + ";";
}

// builtin_interfaces/Duration from seconds (0 <= s < 2^31, checked by the caller): the same
// split into whole seconds and nanoseconds (0 .. 999999999) as a Time's.
inline builtin_interfaces_msg_dds__Duration_ ros_duration(double s) {
  const builtin_interfaces_msg_dds__Time_ t = ros_time(seconds_to_ns(s));
  builtin_interfaces_msg_dds__Duration_ d{};
  d.sec = t.sec;
  d.nanosec = t.nanosec;
  return d;
}

inline double duration_seconds(const builtin_interfaces_msg_dds__Duration_& d) {
  return ros_seconds(builtin_interfaces_msg_dds__Time_{d.sec, d.nanosec});
}

}  // namespace dener_dds
