// The C entry points of dds.h: argument checks, then the node; every exception becomes a
// status and a message in dener_dds_last_error().
#include <cmath>
#include <cstring>
#include <string>

#include "internal.hpp"
#include "options_fields.hpp"
#include "service_wire.hpp"
#include "wire.hpp"

using dener_dds::check_text;
using dener_dds::Node;

struct dener_dds_node {
  Node impl;
  explicit dener_dds_node(const dener_dds_options& o) : impl(o) {}
};

namespace {

using dener_dds::fail;
using dener_dds::guard;
using dener_dds::require_not_null;

[[noreturn]] void invalid(const std::string& msg) { fail(DENER_ERR_INVALID_ARGUMENT, msg); }

const dener_dds_node* node_of(const dener_dds_node* node) {
  require_not_null(node, "node");
  return node;
}

void check_drone(const dener_dds_node* node, int32_t drone) {
  if (drone < 0 || drone >= node->impl.n_drones())
    invalid("drone " + std::to_string(drone) + " is not in 0 .. " + std::to_string(node->impl.n_drones() - 1));
}

void check_service(int32_t service) {
  if (service < 0 || service >= DENER_DDS_SERVICE_COUNT)
    invalid("service = " + std::to_string(service) + " is not a dener_dds_service (0 .. " +
            std::to_string(DENER_DDS_SERVICE_COUNT - 1) + ")");
}

bool finite(std::initializer_list<double> v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace

extern "C" {

DENER_DDS_API int32_t dener_dds_abi_version(void) { return DENER_DDS_ABI_VERSION; }

DENER_DDS_API const char* dener_dds_last_error(void) { return dener_dds::LastError::get(); }

DENER_DDS_API double dener_dds_clock_monotonic(void) { return dener_dds::monotonic_s(); }
DENER_DDS_API double dener_dds_clock_realtime(void) { return dener_dds::realtime_s(); }

DENER_DDS_API dener_status dener_dds_options_default(dener_dds_options* opts, size_t struct_size) {
  return guard(__func__, [&] {
    dener::boundary::write_default(opts, "opts", struct_size, dener_dds::kOptionsV1Size,
                                   dener_dds::default_options());
  });
}

DENER_DDS_API dener_status dener_dds_options_field_count(int32_t* count) {
  return guard(__func__, [&] {
    require_not_null(count, "count");
    *count = static_cast<int32_t>(dener_dds::options_reflection().rows.size());
  });
}

DENER_DDS_API dener_status dener_dds_options_field_info_get(int32_t index, dener_config_field_info* info) {
  return guard(__func__, [&] {
    dener::boundary::field_info_get(dener_dds::options_reflection(), index, info, "dener_dds_options");
  });
}

DENER_DDS_API dener_status dener_dds_node_create(const dener_dds_options* opts, dener_dds_node** out) {
  return guard(__func__, [&] {
    require_not_null(out, "out");
    *out = nullptr;
    const dener_dds_options o = dener_dds::read_options(opts);
    dener_dds::validate(o);
    *out = new dener_dds_node(o);
  });
}

DENER_DDS_API void dener_dds_node_destroy(dener_dds_node* node) {
  try {
    delete node;
  } catch (...) {
    // A destructor that throws would be a bug; nothing may cross the boundary.
  }
}

DENER_DDS_API dener_status dener_dds_node_info_get(const dener_dds_node* node, int32_t* n_drones, int32_t* mode,
                                               int32_t* role) {
  return guard(__func__, [&] {
    node_of(node);
    if (n_drones) *n_drones = node->impl.n_drones();
    if (mode) *mode = node->impl.mode();
    if (role) *role = node->impl.role();
  });
}

DENER_DDS_API dener_status dener_dds_node_topic_name_get(const dener_dds_node* node, int32_t topic, int32_t drone, char* buf,
                                                size_t cap, size_t* needed) {
  return guard(__func__, [&] {
    node_of(node);
    const std::string* name = nullptr;
    switch (topic) {
      case DENER_DDS_TOPIC_SETPOINT:
        check_drone(node, drone);
        name = &node->impl.drone(drone).setpoint_topic;
        break;
      case DENER_DDS_TOPIC_POSE:
        check_drone(node, drone);
        name = &node->impl.drone(drone).pose_topic;
        break;
      case DENER_DDS_TOPIC_ESTOP:
        name = &node->impl.estop_topic();
        break;
      case DENER_DDS_TOPIC_STATUS:
        if (node->impl.mode() != DENER_DDS_NATIVE)
          fail(DENER_ERR_STATE, "the fleet status topic exists in native mode only");
        name = &node->impl.status_topic();
        break;
      default:
        invalid("topic = " + std::to_string(topic) + " is not a dener_dds_topic (0 .. 3)");
    }
    if (needed) *needed = name->size() + 1;
    require_not_null(buf, "buf");
    if (cap < name->size() + 1)
      fail(DENER_ERR_BUFFER_TOO_SMALL,
                  "buf holds " + std::to_string(cap) + " bytes, the name needs " + std::to_string(name->size() + 1));
    std::memcpy(buf, name->c_str(), name->size() + 1);
  });
}

DENER_DDS_API dener_status dener_dds_node_matched_get(const dener_dds_node* node, int32_t drone, int32_t* setpoint_peers,
                                             int32_t* pose_peers) {
  return guard(__func__, [&] {
    node_of(node);
    check_drone(node, drone);
    node->impl.matched(drone, setpoint_peers, pose_peers);
  });
}

DENER_DDS_API dener_status dener_dds_setpoint_publish(dener_dds_node* node, int32_t drone,
                                                      const dener_dds_setpoint* sp) {
  return guard(__func__, [&] {
    node_of(node);
    check_drone(node, drone);
    require_not_null(sp, "setpoint");
    if (!finite({sp->x, sp->y, sp->z, sp->yaw, sp->vx, sp->vy, sp->vz}))
      invalid("the setpoint of drone " + std::to_string(drone) + " is not finite: no NaN/Inf setpoint is sent");
    node->impl.publish_setpoint(drone, *sp);
  });
}

DENER_DDS_API dener_status dener_dds_setpoint_take(dener_dds_node* node, int32_t drone, dener_dds_setpoint* sp,
                                                   int32_t* fresh) {
  return guard(__func__, [&] {
    node_of(node);
    check_drone(node, drone);
    require_not_null(sp, "setpoint");
    require_not_null(fresh, "fresh");
    *fresh = node->impl.take_setpoint(drone, sp) ? 1 : 0;
  });
}

DENER_DDS_API dener_status dener_dds_pose_publish(dener_dds_node* node, int32_t drone, const dener_dds_pose* pose) {
  return guard(__func__, [&] {
    node_of(node);
    check_drone(node, drone);
    require_not_null(pose, "pose");
    node->impl.publish_pose(drone, *pose);
  });
}

DENER_DDS_API dener_status dener_dds_pose_take(dener_dds_node* node, int32_t drone, dener_dds_pose* pose,
                                               int32_t* fresh) {
  return guard(__func__, [&] {
    node_of(node);
    check_drone(node, drone);
    require_not_null(pose, "pose");
    require_not_null(fresh, "fresh");
    *fresh = node->impl.take_pose(drone, pose) ? 1 : 0;
  });
}

DENER_DDS_API dener_status dener_dds_pose_take_all(dener_dds_node* node, int32_t drone, dener_dds_pose* poses,
                                                   size_t cap, size_t* n) {
  return guard(__func__, [&] {
    node_of(node);
    check_drone(node, drone);
    require_not_null(n, "n");
    if (cap > 0) require_not_null(poses, "poses");
    *n = node->impl.take_poses(drone, poses, cap);
  });
}

DENER_DDS_API dener_status dener_dds_mocap_publish(dener_dds_node* node, const char* const* names,
                                                   const dener_dds_pose* poses, size_t n, double stamp) {
  return guard(__func__, [&] {
    node_of(node);
    constexpr size_t kMaxBodies = 65535;
    if (n > kMaxBodies) invalid("n = " + std::to_string(n) + " is outside [0, " + std::to_string(kMaxBodies) + "]");
    if (n > 0) {
      require_not_null(names, "names");
      require_not_null(poses, "poses");
    }
    for (size_t k = 0; k < n; ++k) {
      const std::string what = "names[" + std::to_string(k) + "]";
      require_not_null(names[k], what.c_str());
      if (names[k][0] == '\0') invalid(what + " is \"\"");
      check_text(names[k], 255, what.c_str());
    }
    node->impl.publish_mocap(names, poses, n, stamp > 0 ? dener_dds::seconds_to_ns(stamp) : node->impl.now_ns());
  });
}

DENER_DDS_API dener_status dener_dds_clock_publish(dener_dds_node* node, double t) {
  return guard(__func__, [&] {
    node_of(node);
    // builtin_interfaces/Time's sec is an int32: [0, 2^31) seconds.
    if (!(t >= 0.0 && t < 2147483648.0)) invalid("t = " + std::to_string(t) + " is outside [0, 2^31) seconds");
    node->impl.publish_clock(dener_dds::seconds_to_ns(t));
  });
}

DENER_DDS_API dener_status dener_dds_node_clock_get(dener_dds_node* node, double* now, int32_t* valid) {
  return guard(__func__, [&] {
    node_of(node);
    bool ok = false;
    const int64_t ns = node->impl.now_ns(&ok);
    if (now) *now = dener_dds::ros_seconds(dener_dds::ros_time(ns));  // whole seconds apart: exact
    if (valid) *valid = ok ? 1 : 0;
  });
}

DENER_DDS_API const char* dener_dds_service_name(int32_t service) {
  return service >= 0 && service < DENER_DDS_SERVICE_COUNT ? dener_dds::service_type(service).name : nullptr;
}

DENER_DDS_API dener_status dener_dds_service_ready_get(const dener_dds_node* node, int32_t service, int32_t* ready) {
  return guard(__func__, [&] {
    node_of(node);
    check_service(service);
    require_not_null(ready, "ready");
    *ready = node->impl.service_ready(service) ? 1 : 0;
  });
}

DENER_DDS_API dener_status dener_dds_service_call(dener_dds_node* node, const dener_dds_service_request* req,
                                                  int64_t* seq) {
  return guard(__func__, [&] {
    node_of(node);
    require_not_null(req, "req");
    require_not_null(seq, "seq");
    check_service(req->service);
    if (req->service != DENER_DDS_SERVICE_EMERGENCY && (req->group_mask < 0 || req->group_mask > 255))
      invalid("req->group_mask = " + std::to_string(req->group_mask) + " is outside [0, 255]");
    if (req->service == DENER_DDS_SERVICE_TAKEOFF || req->service == DENER_DDS_SERVICE_LAND) {
      // float32 on the wire: a finite double beyond FLT_MAX would become Inf.
      if (!(std::fabs(req->height) <= 3.0e38)) invalid("req->height is not a finite float32");
      if (!(req->duration >= 0.0 && req->duration < 2147483648.0))
        invalid("req->duration = " + std::to_string(req->duration) + " is outside [0, 2^31) seconds");
    }
    *seq = node->impl.call_service(*req);
  });
}

DENER_DDS_API dener_status dener_dds_service_reply_take(dener_dds_node* node, int32_t service, int64_t seq,
                                                        int32_t* replied) {
  return guard(__func__, [&] {
    node_of(node);
    check_service(service);
    require_not_null(replied, "replied");
    *replied = node->impl.service_replied(service, seq) ? 1 : 0;
  });
}

DENER_DDS_API dener_status dener_dds_service_request_take(dener_dds_node* node, dener_dds_service_request* req,
                                                          int32_t* fresh) {
  return guard(__func__, [&] {
    node_of(node);
    require_not_null(req, "req");
    require_not_null(fresh, "fresh");
    *fresh = node->impl.take_service_request(req) ? 1 : 0;
  });
}

DENER_DDS_API dener_status dener_dds_service_reply_send(dener_dds_node* node, const dener_dds_service_request* req) {
  return guard(__func__, [&] {
    node_of(node);
    require_not_null(req, "req");
    check_service(req->service);
    node->impl.send_service_reply(*req);
  });
}

DENER_DDS_API dener_status dener_dds_estop_publish(dener_dds_node* node, int32_t engaged, const char* reason) {
  return guard(__func__, [&] {
    node_of(node);
    if (reason) check_text(reason, 255, "reason");
    node->impl.publish_estop(engaged != 0, reason);
  });
}

DENER_DDS_API dener_status dener_dds_estop_take(dener_dds_node* node, int32_t* engaged, int32_t* released) {
  return guard(__func__, [&] {
    node_of(node);
    bool e = false, r = false;
    node->impl.take_estop(&e, &r);
    if (engaged) *engaged = e ? 1 : 0;
    if (released) *released = r ? 1 : 0;
  });
}

DENER_DDS_API dener_status dener_dds_status_publish(dener_dds_node* node, int32_t estop, const int32_t* modes,
                                                    size_t n_modes) {
  return guard(__func__, [&] {
    node_of(node);
    require_not_null(modes, "modes");
    if (n_modes < static_cast<size_t>(node->impl.n_drones()))
      fail(DENER_ERR_BUFFER_TOO_SMALL, "modes holds " + std::to_string(n_modes) + " values, the node has " +
                                                  std::to_string(node->impl.n_drones()) + " drones");
    node->impl.publish_status(estop != 0, modes);
  });
}

DENER_DDS_API dener_status dener_dds_status_take(dener_dds_node* node, int32_t* estop, int32_t* modes, size_t n_modes,
                                                 int32_t* fresh) {
  return guard(__func__, [&] {
    node_of(node);
    require_not_null(estop, "estop");
    require_not_null(modes, "modes");
    require_not_null(fresh, "fresh");
    if (n_modes < static_cast<size_t>(node->impl.n_drones()))
      fail(DENER_ERR_BUFFER_TOO_SMALL, "modes holds " + std::to_string(n_modes) + " values, the node has " +
                                                  std::to_string(node->impl.n_drones()) + " drones");
    // Into scratch first: nothing changes for the caller when no status came.
    int32_t e = *estop;
    std::vector<int32_t> m(modes, modes + node->impl.n_drones());
    const bool got = node->impl.take_status(&e, m.data());
    if (got) {
      *estop = e;
      std::copy(m.begin(), m.end(), modes);
    }
    *fresh = got ? 1 : 0;
  });
}

}  // extern "C"
