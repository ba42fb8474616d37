// dener_dds_options: its defaults, checks and reflection, all from DENER_DDS_OPTIONS_FIELDS
// (options_fields.hpp), and the build-time tie of that table to dds.h's struct.
#include <cstring>
#include <set>
#include <string>

#include "dener/boundary/field_c.hpp"
#include "internal.hpp"
#include "options_fields.hpp"

namespace dener_dds {
namespace {

DENER_TABLE_MATCHES(DENER_DDS_OPTIONS_FIELDS, dener_dds_options)
// The table's rule for a string list: its length is the int32_t row right after it.
static_assert(offsetof(dener_dds_options, n_drones) > offsetof(dener_dds_options, drone_names) &&
                  offsetof(dener_dds_options, n_drones) < offsetof(dener_dds_options, frame_id),
              "n_drones must follow drone_names");

[[noreturn]] void invalid(const std::string& msg) { fail(DENER_ERR_INVALID_ARGUMENT, msg); }

// The table's checks, in the struct's order. dds's messages name the field alone ("mode = 2 ...").
void check_fields(const dener_dds_options& c) {
  static constexpr const char* kPrefix = "";
  DENER_DDS_OPTIONS_FIELDS(DENER_FIELD_CHECK_C)
}

// What a drone name and a topic name's tokens are made of: [A-Za-z0-9_].
bool is_letter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_word_char(char c) { return is_letter(c) || is_digit(c) || c == '_'; }

void check_name(const char* s, int32_t i) {
  const std::string where = "drone_names[" + std::to_string(i) + "]";
  require_not_null(s, where.c_str());
  constexpr size_t kMax = kMaxNameBytes;
  const size_t n = strnlen(s, kMax + 1);
  if (n == 0 || n > kMax) invalid(where + " must have 1 .. " + std::to_string(kMax) + " characters");
  if (!is_letter(s[0])) invalid(where + " = \"" + std::string(s, n) + "\" must start with a letter");
  for (size_t k = 0; k < n; ++k)
    if (!is_word_char(s[k]))
      invalid(where + " = \"" + std::string(s, n) + "\" may hold only letters, digits and '_' (it becomes a topic name)");
}

// mocap_topic: a ROS 2 topic name (rmw's rules for a fully qualified one, the leading '/'
// optional): tokens of [A-Za-z0-9_], none empty or starting with a digit, separated by '/'.
void check_topic(const char* s) {
  const std::string t(s);
  const std::string where = "mocap_topic = \"" + t + "\" ";
  const size_t start = t[0] == '/' ? 1 : 0;
  if (start == t.size()) invalid(where + "names no topic");
  size_t token = start;  // where the current token began
  for (size_t k = start; k <= t.size(); ++k) {
    if (k == t.size() || t[k] == '/') {
      if (k == token) invalid(where + "has an empty token (\"//\" or a trailing '/')");
      if (is_digit(t[token])) invalid(where + "has a token starting with a digit");
      token = k + 1;
    } else if (!is_word_char(t[k])) {
      invalid(where + "may hold only letters, digits, '_' and '/' (a ROS 2 topic name)");
    }
  }
}

// ros_node_name: rmw's rule for a node name: [A-Za-z0-9_], not starting with a digit.
void check_node_name(const char* s) {
  const std::string n(s);
  const std::string where = "ros_node_name = \"" + n + "\" ";
  if (is_digit(n[0])) invalid(where + "starts with a digit");
  for (char c : n)
    if (!is_word_char(c)) invalid(where + "may hold only letters, digits and '_' (a ROS 2 node name)");
}

}  // namespace

std::string mocap_dds_topic(const char* ros_topic) {
  const std::string t = ros_topic ? ros_topic : "/poses";
  return "rt" + (t[0] == '/' ? t : "/" + t);
}

void check_text(const char* s, size_t max, const char* what) {
  const size_t n = strnlen(s, max + 1);
  if (n > max) invalid(std::string(what) + " is longer than " + std::to_string(max) + " bytes");
  for (size_t i = 0; i < n; ++i)
    if (s[i] < 0x20 || s[i] > 0x7e) invalid(std::string(what) + " must be printable ASCII");
}

dener_dds_options default_options() {
  const OptionValues c{};
  dener_dds_options o;
  std::memset(&o, 0, sizeof o);  // the padding too: the struct is copied byte by byte
  o.struct_size = static_cast<uint32_t>(sizeof o);
  DENER_DDS_OPTIONS_FIELDS(DENER_FIELD_TO_C)
  return o;
}

dener_dds_options read_options(const dener_dds_options* in) {
  return dener::boundary::read_sized(in, kOptionsV1Size, default_options(), "opts");
}

void validate(const dener_dds_options& o) {
  check_fields(o);
  require_not_null(o.drone_names, "drone_names");
  std::set<std::string> seen;
  for (int32_t i = 0; i < o.n_drones; ++i) {
    check_name(o.drone_names[i], i);
    if (!seen.insert(o.drone_names[i]).second)
      invalid("drone_names[" + std::to_string(i) + "] = \"" + o.drone_names[i] + "\" appears twice");
  }
  if (o.frame_id) check_text(o.frame_id, kMaxFrameIdBytes, "frame_id");
  if (o.config && o.config[0] == '\0') invalid("config is \"\": pass NULL for Cyclone's default rule");
  if (o.security && o.security[0] == '\0') invalid("security is \"\": pass NULL for an unsecured node");
  if (o.mocap_topic) check_topic(o.mocap_topic);
  if (o.pose_source == DENER_DDS_POSES_MOCAP && o.mode != DENER_DDS_ROS2)
    invalid("pose_source = mocap needs mode = ros2 (motion_capture_tracking's NamedPoseArray is a ROS 2 type)");
  if (o.clock_source == DENER_DDS_CLOCK_ROS && o.mode != DENER_DDS_ROS2)
    invalid("clock_source = ros needs mode = ros2 (/clock is a ROS 2 topic)");
  if (o.ros_node_name) {
    if (o.mode != DENER_DDS_ROS2) invalid("ros_node_name needs mode = ros2 (the ROS 2 graph)");
    check_node_name(o.ros_node_name);
  }
  if (o.services == DENER_DDS_SERVICES_CRAZYSWARM2 && o.mode != DENER_DDS_ROS2)
    invalid("services = crazyswarm2 needs mode = ros2 (ROS 2 services)");
}

const dener::boundary::ReflectedTable& options_reflection() {
  static const dener::boundary::ReflectedTable t =
      DENER_REFLECT_TABLE(DENER_DDS_OPTIONS_FIELDS, "dds options", OptionValues, dener_dds_options);
  return t;
}

}  // namespace dener_dds
