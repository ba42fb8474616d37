// Crazyswarm2's fleet-wide services on a node (services crazyswarm2): a ground station is the
// client, a proxy the server, over the request/reply topics rmw_cyclonedds uses (see
// service_wire.hpp and dener_ros2.idl for what was checked where). Nothing here blocks: a
// request goes out at once and its reply is looked for on later calls.
#include <algorithm>
#include <cstring>
#include <string>

#include "dener_ros2.h"
#include "endpoints.hpp"
#include "internal.hpp"
#include "service_wire.hpp"

namespace dener_dds {

namespace {

// How many answered sequence numbers a client remembers per service.
constexpr size_t kRepliesKept = 64;

// rmw_qos_profile_services_default (rmw/qos_profiles.h): KEEP_LAST 10, RELIABLE, VOLATILE.
constexpr int32_t kServiceDepth = 10;

constexpr const char* kGroundAnswers = "a ground-station node calls services, it does not answer them";

int32_t publication_matches(dds_entity_t w) {
  dds_publication_matched_status_t s{};
  check_dds(dds_get_publication_matched_status(w, &s), "dds_get_publication_matched_status");
  return static_cast<int32_t>(s.current_count);
}

int32_t subscription_matches(dds_entity_t r) {
  dds_subscription_matched_status_t s{};
  check_dds(dds_get_subscription_matched_status(r, &s), "dds_get_subscription_matched_status");
  return static_cast<int32_t>(s.current_count);
}

dener_rmw_RequestHeader header_of(uint64_t client, int64_t seq) {
  dener_rmw_RequestHeader h{};
  h.guid = client;
  h.seq = seq;
  return h;
}

// A Takeoff_Request_ or Land_Request_ (the same members, each its own type).
template <class T>
void write_flight_request(dds_entity_t w, const dener_rmw_RequestHeader& h, const dener_dds_service_request& req,
                          const std::string& what) {
  T m{};
  m.header = h;
  m.group_mask = static_cast<uint8_t>(req.group_mask);
  m.height = static_cast<float>(req.height);
  m.duration = ros_duration(req.duration);
  check_dds(dds_write(w, &m), what);
}

// Every response: the header, then rosidl's one uint8 of an empty message (0).
template <class T>
void write_reply(dds_entity_t w, const dener_rmw_RequestHeader& h, const std::string& what) {
  T m{};
  m.header = h;
  check_dds(dds_write(w, &m), what);
}

template <class T, class F>
void take_replies(dds_entity_t r, F&& keep) {
  take_all<T>(r, [&](const T& m, const dds_sample_info_t&) { keep(m.header); });
}

}  // namespace

void Node::require_services() const {
  if (!has_services()) throw Error(DENER_ERR_STATE, "the node's services are none, not crazyswarm2");
}

void Node::create_services() {
  dds_guid_t guid{};
  check_dds(dds_get_guid(participant_, &guid), "dds_get_guid");
  const bool ground = role_ == DENER_DDS_GROUND;
  for (int32_t s = 0; s < DENER_DDS_SERVICE_COUNT; ++s) {
    ServiceEndpoints& e = services_[static_cast<size_t>(s)];
    const ServiceType& type = service_type(s);
    e.request_topic = request_topic(s);
    e.reply_topic = reply_topic(s);
    const dds_entity_t rq = topic(type.request, e.request_topic);
    const dds_entity_t rr = topic(type.response, e.reply_topic);
    // The pair's identity in the user_data, as rmw_cyclonedds's (a counter per participant).
    const std::string user_data = service_id_user_data(guid.v, static_cast<uint32_t>(s + 1), !ground);
    const auto make = [&](dds_entity_t t, bool is_writer, const std::string& name) {
      Qos q;
      endpoint_qos(q.get(), kServiceDepth, is_writer);
      dds_qset_userdata(q.get(), user_data.data(), user_data.size());
      const dds_entity_t ent = is_writer ? dds_create_writer(participant_, t, q.get(), nullptr)
                                         : dds_create_reader(participant_, t, q.get(), nullptr);
      if (ent < 0) refused(ent, is_writer ? "dds_create_writer" : "dds_create_reader", name);
      return ent;
    };
    if (ground) {
      e.request_writer = make(rq, true, e.request_topic);
      e.reply_reader = make(rr, false, e.reply_topic);
      dds_instance_handle_t ih = 0;
      check_dds(dds_get_instance_handle(e.request_writer, &ih), "dds_get_instance_handle");
      e.client = ih;
    } else {
      e.request_reader = make(rq, false, e.request_topic);
      e.reply_writer = make(rr, true, e.reply_topic);
    }
  }
}

bool Node::service_ready(int32_t service) const {
  const ServiceEndpoints& e = services_[static_cast<size_t>(service)];
  require_services();
  if (role_ == DENER_DDS_GROUND)
    return publication_matches(e.request_writer) > 0 && subscription_matches(e.reply_reader) > 0;
  return publication_matches(e.reply_writer) > 0;
}

int64_t Node::call_service(const dener_dds_service_request& req) {
  if (role_ != DENER_DDS_GROUND) throw Error(DENER_ERR_STATE, "a proxy node answers services, it does not call them");
  const ServiceEndpoints& e = services_[static_cast<size_t>(req.service)];
  const char* name = service_type(req.service).name;
  if (!service_ready(req.service))
    throw Error(DENER_ERR_STATE, std::string("no server of ") + name + " is matched (" + e.request_topic + ", " +
                                     e.reply_topic + "): nothing sent");
  const int64_t seq = service_seq_ + 1;
  const dener_rmw_RequestHeader h = header_of(e.client, seq);
  const std::string what = "dds_write " + e.request_topic;
  switch (req.service) {
    case DENER_DDS_SERVICE_TAKEOFF:
      write_flight_request<crazyflie_interfaces_srv_dds__Takeoff_Request_>(e.request_writer, h, req, what);
      break;
    case DENER_DDS_SERVICE_LAND:
      write_flight_request<crazyflie_interfaces_srv_dds__Land_Request_>(e.request_writer, h, req, what);
      break;
    case DENER_DDS_SERVICE_NOTIFY_SETPOINTS_STOP: {
      crazyflie_interfaces_srv_dds__NotifySetpointsStop_Request_ m{};
      m.header = h;
      m.group_mask = static_cast<uint8_t>(req.group_mask);
      m.remain_valid_millisecs = req.remain_valid_ms;
      check_dds(dds_write(e.request_writer, &m), what);
      break;
    }
    default: {
      std_srvs_srv_dds__Empty_Request_ m{};
      m.header = h;
      check_dds(dds_write(e.request_writer, &m), what);
      break;
    }
  }
  service_seq_ = seq;
  return seq;
}

bool Node::service_replied(int32_t service, int64_t seq) {
  if (role_ != DENER_DDS_GROUND) throw Error(DENER_ERR_STATE, "a proxy node sends replies, it does not take them");
  ServiceEndpoints& e = services_[static_cast<size_t>(service)];
  require_services();
  const auto keep = [&](const dener_rmw_RequestHeader& h) {
    if (h.guid != e.client) return;  // another client's (rmw_take_response's srcfilter)
    if (e.replied.size() == kRepliesKept) e.replied.pop_front();
    e.replied.push_back(h.seq);
  };
  switch (service) {
    case DENER_DDS_SERVICE_TAKEOFF:
      take_replies<crazyflie_interfaces_srv_dds__Takeoff_Response_>(e.reply_reader, keep);
      break;
    case DENER_DDS_SERVICE_LAND:
      take_replies<crazyflie_interfaces_srv_dds__Land_Response_>(e.reply_reader, keep);
      break;
    case DENER_DDS_SERVICE_NOTIFY_SETPOINTS_STOP:
      take_replies<crazyflie_interfaces_srv_dds__NotifySetpointsStop_Response_>(e.reply_reader, keep);
      break;
    default:
      take_replies<std_srvs_srv_dds__Empty_Response_>(e.reply_reader, keep);
      break;
  }
  return std::find(e.replied.begin(), e.replied.end(), seq) != e.replied.end();
}

bool Node::take_service_request(dener_dds_service_request* out) {
  if (role_ != DENER_DDS_PROXY) throw Error(DENER_ERR_STATE, kGroundAnswers);
  require_services();
  // Everything waiting in the four readers joins the queue, which is kept in the order the
  // requests were sent (their source stamps): a client that waits for each reply before its
  // next call gets its calls answered in its order.
  const auto queue = [&](int32_t service, const dener_rmw_RequestHeader& h, const dds_sample_info_t& info,
                         dener_dds_service_request r) {
    r.service = service;
    r.seq = h.seq;
    r.client = h.guid;
    const auto at = std::upper_bound(requests_.begin(), requests_.end(), info.source_timestamp,
                                     [](int64_t t, const auto& q) { return t < q.first; });
    requests_.insert(at, {info.source_timestamp, r});
  };
  const auto takeoff_or_land = [&](int32_t service) {
    return [&, service](const auto& m, const dds_sample_info_t& info) {
      dener_dds_service_request r{};
      r.group_mask = m.group_mask;
      r.height = m.height;
      r.duration = duration_seconds(m.duration);
      queue(service, m.header, info, r);
    };
  };
  take_all<crazyflie_interfaces_srv_dds__Takeoff_Request_>(services_[DENER_DDS_SERVICE_TAKEOFF].request_reader,
                                                           takeoff_or_land(DENER_DDS_SERVICE_TAKEOFF));
  take_all<crazyflie_interfaces_srv_dds__Land_Request_>(services_[DENER_DDS_SERVICE_LAND].request_reader,
                                                        takeoff_or_land(DENER_DDS_SERVICE_LAND));
  take_all<crazyflie_interfaces_srv_dds__NotifySetpointsStop_Request_>(
      services_[DENER_DDS_SERVICE_NOTIFY_SETPOINTS_STOP].request_reader,
      [&](const auto& m, const dds_sample_info_t& info) {
        dener_dds_service_request r{};
        r.group_mask = m.group_mask;
        r.remain_valid_ms = m.remain_valid_millisecs;
        queue(DENER_DDS_SERVICE_NOTIFY_SETPOINTS_STOP, m.header, info, r);
      });
  take_all<std_srvs_srv_dds__Empty_Request_>(services_[DENER_DDS_SERVICE_EMERGENCY].request_reader,
                                             [&](const auto& m, const dds_sample_info_t& info) {
                                               queue(DENER_DDS_SERVICE_EMERGENCY, m.header, info, {});
                                             });
  if (requests_.empty()) return false;
  *out = requests_.front().second;
  requests_.pop_front();
  return true;
}

void Node::send_service_reply(const dener_dds_service_request& req) {
  if (role_ != DENER_DDS_PROXY) throw Error(DENER_ERR_STATE, kGroundAnswers);
  const ServiceEndpoints& e = services_[static_cast<size_t>(req.service)];
  if (!service_ready(req.service))
    throw Error(DENER_ERR_STATE, std::string("no client reader of ") + service_type(req.service).name +
                                     " is matched (" + e.reply_topic + "): nothing sent");
  const dener_rmw_RequestHeader h = header_of(req.client, req.seq);
  const std::string what = "dds_write " + e.reply_topic;
  switch (req.service) {
    case DENER_DDS_SERVICE_TAKEOFF:
      write_reply<crazyflie_interfaces_srv_dds__Takeoff_Response_>(e.reply_writer, h, what);
      break;
    case DENER_DDS_SERVICE_LAND:
      write_reply<crazyflie_interfaces_srv_dds__Land_Response_>(e.reply_writer, h, what);
      break;
    case DENER_DDS_SERVICE_NOTIFY_SETPOINTS_STOP:
      write_reply<crazyflie_interfaces_srv_dds__NotifySetpointsStop_Response_>(e.reply_writer, h, what);
      break;
    default:
      write_reply<std_srvs_srv_dds__Empty_Response_>(e.reply_writer, h, what);
      break;
  }
}

}  // namespace dener_dds
