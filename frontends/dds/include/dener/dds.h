/*
 * dds.h - the stable C ABI of libdener_dds, dener's Cyclone DDS front end.
 *
 * A node is one DDS participant that talks to a fleet of named drones ("cf1", "cf2", ...):
 *  - as the GROUND station (what `dener deploy` is): it publishes a position setpoint per
 *    drone, takes each drone's latest pose, and publishes / reads the emergency stop;
 *  - as the PROXY (what `dener simproxy` is, or the process that owns the Crazyradio): it
 *    takes the setpoints, publishes the poses, and publishes / reads the emergency stop.
 * It moves data only; it makes no decision. Safety (geofence, stale poses, NaN rejection,
 * e-stop) is the deployment controller's job (dener.h, "Deployment controller"): a pose is
 * handed over exactly as it arrived, NaN included.
 *
 * Wire modes (every type @final, keyless, serialised as XCDR1; every writer RELIABLE,
 * VOLATILE, KEEP_LAST 1 except ros_discovery_info's, which is TRANSIENT_LOCAL as
 * rmw_cyclonedds's, and the services' readers and writers, KEEP_LAST 10; every other reader
 * RELIABLE, VOLATILE, KEEP_LAST 1 except the emergency-stop reader and the pose readers,
 * which keep the last 32 so that no engage is lost and no good pose is hidden by a flood of
 * bad ones, and the mocap and /clock readers, which are BEST_EFFORT so that they match
 * reliable and best-effort writers (motion_capture_tracking's two QoS modes, a simulator's
 * /clock)):
 *  - DENER_DDS_NATIVE: dener's own types (idl/dener_native.idl), one topic per drone:
 *      dener/<name>/setpoint  dener::msg::Setpoint
 *      dener/<name>/pose      dener::msg::Pose
 *      dener/emergency_stop   dener::msg::EmergencyStop
 *      dener/fleet_status     dener::msg::FleetStatus
 *  - DENER_DDS_ROS2: what a ROS 2 node on rmw_cyclonedds sends and expects (idl/dener_ros2.idl),
 *    so that Crazyswarm2's server is the proxy with no bridge:
 *      rt/<name>/cmd_position    crazyflie_interfaces::msg::dds_::Position_   (yaw in degrees)
 *      rt/<name>/cmd_full_state  crazyflie_interfaces::msg::dds_::FullState_  (sim backend)
 *      rt/<name>/pose            geometry_msgs::msg::dds_::PoseStamped_
 *      rt/dener/emergency_stop   std_msgs::msg::dds_::Bool_  (ROS topic /dener/emergency_stop)
 *    or, with pose_source DENER_DDS_POSES_MOCAP, instead of the per-drone pose topics, one
 *    topic for every drone, as motion_capture_tracking publishes it (its ROS topic /poses):
 *      rt/poses                  motion_capture_tracking_interfaces::msg::dds_::NamedPoseArray_
 *    and, with clock_source DENER_DDS_CLOCK_ROS, the simulated time (ROS topic /clock):
 *      rt/clock                  rosgraph_msgs::msg::dds_::Clock_  (read by a ground station,
 *                                written by a proxy; BEST_EFFORT reader, KEEP_LAST 1)
 *    and, with ros_node_name, the ROS 2 graph entry of the participant (written once,
 *    TRANSIENT_LOCAL):
 *      ros_discovery_info        rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_
 *    and, with services, Crazyswarm2's fleet-wide services (see "ROS 2 services"):
 *      rq/all/takeoffRequest, rr/all/takeoffReply  crazyflie_interfaces::srv::dds_::Takeoff_Request_ / _Response_
 *      rq/all/landRequest, rr/all/landReply        ... Land_Request_ / Land_Response_
 *      rq/all/notify_setpoints_stopRequest, ...Reply  ... NotifySetpointsStop_Request_ / _Response_
 *      rq/all/emergencyRequest, rr/all/emergencyReply  std_srvs::srv::dds_::Empty_Request_ / _Response_
 *    (RELIABLE, VOLATILE, KEEP_LAST 10, as rmw_qos_profile_services_default).
 *    There is no fleet status topic in this mode.
 *
 * Conventions: those of dener.h and render.h.
 *  - Every function returns a dener_status (DENER_OK or a negative DENER_ERR_* of dener.h),
 *    except the clocks and dener_dds_abi_version. On error the message is in
 *    dener_dds_last_error() (NOT dener_last_error()) for the calling thread. A DDS failure is
 *    DENER_ERR_IO with Cyclone's return code in the message.
 *  - Handles are opaque, made by dener_dds_node_create and freed by dener_dds_node_destroy;
 *    destroy(NULL) does nothing.
 *  - The options struct begins with uint32_t struct_size; fill it with
 *    dener_dds_options_default(&opts, sizeof opts) (which sets struct_size), then change
 *    fields. Fields are only ever appended; the library reads only the bytes struct_size
 *    covers. The rule is dener.h's, for every struct of the three libraries: a struct_size
 *    (the argument of dener_dds_options_default, opts->struct_size of dener_dds_node_create)
 *    is accepted if it is a size this library has published for dener_dds_options (the first
 *    one or today's: 0.2's, which ends before `security`, and its sizeof in this header),
 *    anything else is DENER_ERR_STRUCT_SIZE.
 *  - Every pointer, index, size and enum is checked; nothing throws or aborts across the
 *    boundary.
 *  - Thread safety: distinct nodes may be used from distinct threads at once; one node must
 *    be used by one thread at a time.
 *  - Units: metres, seconds, radians (the ROS 2 wire converts yaw to degrees and back for
 *    Position_; poses and full states carry a quaternion).
 *  - Nothing is sent anywhere the Cyclone configuration does not allow: to keep a node on one
 *    machine, give it a configuration restricted to the loopback interface (the project ships
 *    frontends/dds/config/loopback.xml).
 */
#ifndef DENER_DDS_H
#define DENER_DDS_H

#include <stddef.h>
#include <stdint.h>

#include "dener/dener.h"

#if defined(_WIN32)
#  if defined(DENER_DDS_BUILDING_LIBRARY)
#    define DENER_DDS_API __declspec(dllexport)
#  else
#    define DENER_DDS_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__)
#  define DENER_DDS_API __attribute__((visibility("default")))
#else
#  define DENER_DDS_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------------
 * Versions, errors, clocks
 * ------------------------------------------------------------------------------------------- */

/* The ABI major of libdener_dds: its SOVERSION. */
#define DENER_DDS_ABI_VERSION 2

DENER_DDS_API int32_t dener_dds_abi_version(void);

/* The message of the last failed dener_dds_* call on this thread ("" if none). Valid until the
 * next dener_dds_* call on this thread. Never NULL. */
DENER_DDS_API const char* dener_dds_last_error(void);

/* Seconds of CLOCK_MONOTONIC (the clock of dener_dds_pose.received) and of CLOCK_REALTIME
 * (the clock of every stamp on the wire: seconds since the Unix epoch, as ROS time). */
DENER_DDS_API double dener_dds_clock_monotonic(void);
DENER_DDS_API double dener_dds_clock_realtime(void);

/* ---------------------------------------------------------------------------------------------
 * Nodes
 * ------------------------------------------------------------------------------------------- */

typedef enum dener_dds_mode {
  DENER_DDS_NATIVE = 0, /* dener's own IDL */
  DENER_DDS_ROS2 = 1    /* rmw_cyclonedds names and types (Crazyswarm2) */
} dener_dds_mode;

typedef enum dener_dds_role {
  DENER_DDS_GROUND = 0, /* writes setpoints (and fleet status), reads poses */
  DENER_DDS_PROXY = 1   /* reads setpoints (and fleet status), writes poses */
} dener_dds_role;        /* both roles write and read the emergency stop */

typedef enum dener_dds_setpoint_type {
  DENER_DDS_SETPOINT_POSITION = 0,  /* ros2: cmd_position (Crazyswarm2's hardware backends)   */
  DENER_DDS_SETPOINT_FULL_STATE = 1 /* ros2: cmd_full_state (its sim backend needs this one)  */
} dener_dds_setpoint_type;

typedef enum dener_dds_pose_source {
  DENER_DDS_POSES_PER_DRONE = 0, /* one pose topic per drone (the topics above) */
  DENER_DDS_POSES_MOCAP = 1      /* ros2: one NamedPoseArray topic for all (motion_capture_tracking) */
} dener_dds_pose_source;

typedef enum dener_dds_clock_source {
  DENER_DDS_CLOCK_SYSTEM = 0, /* stamps and ages on CLOCK_REALTIME */
  DENER_DDS_CLOCK_ROS = 1     /* ros2: simulated time from /clock (rosgraph_msgs/Clock) */
} dener_dds_clock_source;

typedef enum dener_dds_services {
  DENER_DDS_SERVICES_NONE = 0,       /* no service endpoints */
  DENER_DDS_SERVICES_CRAZYSWARM2 = 1 /* ros2: Crazyswarm2's /all/ services (see "ROS 2 services") */
} dener_dds_services;

typedef struct dener_dds_options {
  uint32_t struct_size; /* set by dener_dds_options_default */

  int32_t mode;          /* dener_dds_mode; default DENER_DDS_NATIVE */
  int32_t role;          /* dener_dds_role; default DENER_DDS_GROUND */
  /* ros2 ground stations: which setpoint topic is written; default POSITION. A ros2 proxy
   * reads both topics and hands over the newer sample. Native mode has one setpoint type
   * (with velocities) and ignores this field. */
  int32_t setpoint_type;
  uint32_t domain_id;    /* DDS domain (ROS_DOMAIN_ID), 0 .. 232; default 0 */

  /* Cyclone DDS configuration for the domain, as CYCLONEDDS_URI takes it: XML, or file://
   * URIs, comma-separated. NULL (the default): Cyclone's own rule (the CYCLONEDDS_URI
   * environment variable, else its defaults). Copied; need not outlive the call. The first
   * node of a domain in a process configures it; later nodes of the same domain share it. */
  const char* config;

  /* The drones, n_drones (1 .. 1024) distinct names of 1 .. 63 characters [A-Za-z0-9_]
   * starting with a letter (they become topic names). Index i of every per-drone call below
   * is drone_names[i]. Copied; need not outlive the call. Default NULL / 0 (must be set). */
  const char* const* drone_names;
  int32_t n_drones;

  /* ros2: header.frame_id of what this node writes (ASCII, at most 255 bytes); default
   * "world", Crazyswarm2's. Copied. */
  const char* frame_id;

  /* Appended in 0.3 (a caller compiled against 0.2's header passes the smaller struct_size and
   * gets the default).
   * DDS Security (authentication, access control, encryption; OMG DDS Security 1.1 with the
   * plugins Cyclone DDS ships), SROS2-compatible: the folder of this node's enclave, as
   * `dener keystore create-enclave` or ROS 2's `ros2 security create_enclave` writes it
   * (<keystore>/enclaves/<enclave>): identity_ca.cert.pem, cert.pem, key.pem,
   * permissions_ca.cert.pem, governance.p7s, permissions.p7s (crl.pem if present). The
   * participant then talks only to participants whose certificate the identity CA signed and
   * whose permissions the permissions CA signed, and only on the topics those permissions
   * grant; a writer or reader the node's own permissions do not grant fails creation
   * (DENER_ERR_STATE naming the topic), except the emergency-stop writer, which is left out
   * (dener_dds_estop_publish is then DENER_ERR_STATE). A missing file is
   * DENER_ERR_INVALID_ARGUMENT; files Cyclone refuses (a certificate or signature that does
   * not verify, an expired grant, a domain the governance does not cover) are DENER_ERR_IO.
   * NULL (the default): no security; every participant of the domain is trusted. Copied. */
  const char* security;

  /* Appended in 0.3, as `security` (a caller compiled against 0.2's header passes the smaller
   * struct_size and gets these defaults).
   * Where the poses come from: dener_dds_pose_source; default DENER_DDS_POSES_PER_DRONE.
   * DENER_DDS_POSES_MOCAP needs mode DENER_DDS_ROS2 (else DENER_ERR_INVALID_ARGUMENT): the
   * node reads (ground) or writes (proxy) one topic of
   * motion_capture_tracking_interfaces/msg/NamedPoseArray (a std_msgs/Header, then a sequence
   * of NamedPose: a string name and a geometry_msgs/Pose), as motion_capture_tracking
   * publishes every rigid body of a motion-capture frame, instead of the per-drone pose
   * topics. A ground station hands its bodies over per drone through dener_dds_pose_take and
   * dener_dds_pose_take_all as if they had come on the drone's own topic: a body whose name
   * equals drone_names[i] (exactly, case included) is a pose of drone i, stamped with the
   * message's header stamp, its yaw from the quaternion, its seq 0; a body of another name is
   * ignored; a drone a message does not list gets nothing from it (so its latest pose ages, as
   * when its own topic falls silent). Each drone keeps its last DENER_DDS_POSE_HISTORY poses
   * between two takes (a message naming a drone twice gives it two). A proxy publishes frames
   * with dener_dds_mocap_publish (dener_dds_pose_publish sends a frame of that drone alone).
   * dener_dds_node_topic_name_get(DENER_DDS_TOPIC_POSE, i) is the mocap topic for every i,
   * and dener_dds_node_matched_get's pose_peers counts its peers (the same for every drone). */
  int32_t pose_source;
  /* mocap: the ROS 2 topic of the NamedPoseArray, "/" and tokens of [A-Za-z0-9_] separated by
   * single '/', none starting with a digit, at most 255 bytes (e.g. "/poses", "/mocap/poses";
   * a name without the leading '/' is taken from the root). Its DDS topic is "rt" + the name
   * ("rt/poses"). NULL (the default): "/poses", motion_capture_tracking's. Checked even with
   * per-drone poses, where it is not used. Copied. */
  const char* mocap_topic;

  /* Appended in 0.3, as `security`.
   * The clock of the stamps: dener_dds_clock_source; default DENER_DDS_CLOCK_SYSTEM (realtime,
   * dener_dds_clock_realtime). DENER_DDS_CLOCK_ROS needs mode DENER_DDS_ROS2 (else
   * DENER_ERR_INVALID_ARGUMENT): ROS 2's simulated time, rosgraph_msgs/msg/Clock on the DDS topic
   * rt/clock (ROS /clock), as a ROS 2 node with use_sim_time keeps it when a simulator (such as
   * Crazyswarm2's sim backend) drives time.
   *  - A ground station reads /clock (a BEST_EFFORT reader, so that it matches reliable and
   *    best-effort publishers, keeping the last sample; each sample is recorded as it arrives,
   *    on Cyclone's receive thread). Its time is the latest /clock value; before the first one
   *    it has none (dener_dds_node_clock_get: valid 0). A pose's age (dener_dds_pose.age) is
   *    then measured in that time plus the time since it last moved:
   *      age = (latest /clock - stamp) + (monotonic now - monotonic time that /clock value
   *            first arrived)
   *    so that poses of a running simulation are as old as the simulation says (a pose taken
   *    between two /clock samples ages with the monotonic clock meanwhile), while a clock that
   *    stops (a paused or dead simulator) makes every pose grow old on the monotonic clock: a
   *    controller then holds and lands as it does when poses stop. Before the first /clock the
   *    age is NaN (no pose can be placed in time).
   *  - A proxy publishes /clock with dener_dds_clock_publish (it is the simulator); its time is
   *    the last value it published (none before the first).
   * Either role stamps what it sends with "now" (a stamp <= 0) from that time: 0 before the
   * first /clock, as a ROS 2 node's clock reads 0 then. */
  int32_t clock_source;

  /* Appended in 0.3, as `security`.
   * ROS 2 graph presence (mode DENER_DDS_ROS2 only, else DENER_ERR_INVALID_ARGUMENT): the name of
   * the ROS 2 node this participant shows as, so that `ros2 node list` lists it (as
   * /<ros_node_name>, in the namespace "/"): 1 .. 255 characters [A-Za-z0-9_], not starting
   * with a digit (rmw's rule), e.g. "dener_deploy". The participant then looks like
   * rmw_cyclonedds's: its QoS user_data is "enclave=<enclave>;" (the enclave is "/", or with
   * `security` the part of its folder after ".../enclaves/", e.g. "/dener/ground"), and once
   * every endpoint exists it publishes one rmw_dds_common/msg/ParticipantEntitiesInfo on the DDS
   * topic ros_discovery_info (RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1, as rmw_cyclonedds does):
   * the participant's GID and one node, with the GIDs of every reader and writer above (a GID is
   * the entity's 16-byte DDS GUID). The message is Iron's and later's (Jazzy, Kilted, Rolling:
   * 16-byte Gid); Humble's Gid has 24 bytes, so Humble's tools do not read it. With `security`
   * the permissions must grant publishing ros_discovery_info. NULL (the default): no graph
   * entry, the participant's user_data is empty. Copied. */
  const char* ros_node_name;

  /* Appended in 0.3, as `security`.
   * ROS 2 services (mode DENER_DDS_ROS2 only, else DENER_ERR_INVALID_ARGUMENT): with
   * DENER_DDS_SERVICES_CRAZYSWARM2 a ground station is a client and a proxy a server of
   * Crazyswarm2's fleet-wide services /all/takeoff, /all/land, /all/notify_setpoints_stop and
   * /all/emergency, over the request/reply topics rmw_cyclonedds uses (see "ROS 2 services"
   * below). With `security` the permissions must grant their topics. Default
   * DENER_DDS_SERVICES_NONE: none. */
  int32_t services;
} dener_dds_options;

/* Fill *opts with the defaults; struct_size is sizeof(dener_dds_options) as the caller compiled
 * it. Errors: DENER_ERR_STRUCT_SIZE (*opts is not written). */
DENER_DDS_API dener_status dener_dds_options_default(dener_dds_options* opts, size_t struct_size);

/* Reflection: the library describes every field of dener_dds_options itself (name, type,
 * offset, size, range, default, enum names and a one-line doc, in the struct's order), with
 * dener.h's dener_config_field_info, as libdener describes its config structs. Its fields'
 * types: ENUM (mode, role, setpoint_type, pose_source, clock_source, services: names "native" / "ros2",
 * "ground" / "proxy", "position" / "full_state", "per_drone" / "mocap", "system" / "ros", "none" /
 * "crazyswarm2"), UINT32 (domain_id), STRING
 * (config, frame_id, security, mocap_topic, ros_node_name: min and max bound their length), STRING_LIST
 * (drone_names: its length is n_drones, the INT32 field after it; min and max bound each
 * name's length). n_drones' default, 0, is outside its range: it must be set. Strings it
 * returns are static. */

/* *count receives the number of fields of dener_dds_options (struct_size not counted). */
DENER_DDS_API dener_status dener_dds_options_field_count(int32_t* count);

/* Field `index` (0 .. count-1, in the struct's order) into *info; the caller sets
 * info->struct_size to sizeof(dener_config_field_info). Its default_value is what
 * dener_dds_options_default writes. Errors: DENER_ERR_INVALID_ARGUMENT for an index out of
 * range, DENER_ERR_STRUCT_SIZE. */
DENER_DDS_API dener_status dener_dds_options_field_info_get(int32_t index, dener_config_field_info* info);

typedef struct dener_dds_node dener_dds_node;

/* Create the participant and every topic, reader and writer of the role. */
DENER_DDS_API dener_status dener_dds_node_create(const dener_dds_options* opts, dener_dds_node** out);
DENER_DDS_API void dener_dds_node_destroy(dener_dds_node* node);

/* The number of drones, mode and role of a node. Any out pointer may be NULL. */
DENER_DDS_API dener_status dener_dds_node_info_get(const dener_dds_node* node, int32_t* n_drones, int32_t* mode,
                                               int32_t* role);

typedef enum dener_dds_topic {
  DENER_DDS_TOPIC_SETPOINT = 0, /* the setpoint topic of drone `drone` this node writes (ground)
                                 * or the first one it reads (proxy) */
  DENER_DDS_TOPIC_POSE = 1,     /* the pose topic of drone `drone` (mocap: the one of all) */
  DENER_DDS_TOPIC_ESTOP = 2,    /* the emergency-stop topic (drone ignored) */
  DENER_DDS_TOPIC_STATUS = 3    /* the fleet status topic (native only; drone ignored) */
} dener_dds_topic;

/* The DDS name of a topic, NUL-terminated, into buf (capacity cap bytes). *needed (may be
 * NULL) receives the length with the NUL. A buffer too small is DENER_ERR_BUFFER_TOO_SMALL
 * (with *needed set). Topic names ("rt/cf1/cmd_position") are for logs and documentation. */
DENER_DDS_API dener_status dener_dds_node_topic_name_get(const dener_dds_node* node, int32_t topic, int32_t drone, char* buf,
                                                size_t cap, size_t* needed);

/* Discovery: how many remote endpoints match drone `drone`'s topics. For a ground station,
 * *setpoint_peers is the number of readers matched by its setpoint writer and *pose_peers the
 * number of writers matched by its pose reader; for a proxy the other way round (writers of
 * setpoints, readers of poses; a ros2 proxy counts both setpoint topics). Either pointer may be
 * NULL. */
DENER_DDS_API dener_status dener_dds_node_matched_get(const dener_dds_node* node, int32_t drone, int32_t* setpoint_peers,
                                             int32_t* pose_peers);

/* ---------------------------------------------------------------------------------------------
 * Setpoints and poses
 * ------------------------------------------------------------------------------------------- */

typedef struct dener_dds_setpoint {
  double x, y, z;    /* metres */
  double yaw;        /* radians */
  double vx, vy, vz; /* the velocity the setpoint implies, m/s (native and full-state; a
                      * cmd_position carries none, so it is 0 on take) */
  int32_t mode;      /* native: the sender's dener_deploy_mode (0 if unknown); ros2: 0 */
  int32_t type;      /* on take: the dener_dds_setpoint_type it came as; ignored on publish */
  /* On publish: the stamp to send, realtime seconds (clock_source ros: simulated seconds); <= 0
   * means now. On take: the sender's stamp. */
  double stamp;
  double received;   /* on take: dener_dds_clock_monotonic() when taken; ignored on publish */
  uint64_t seq;      /* on take: native: the sender's sequence number, ros2: 0; ignored on publish */
} dener_dds_setpoint;

typedef struct dener_dds_pose {
  double x, y, z; /* metres */
  double yaw;     /* radians (ros2: from the quaternion's rotation about z) */
  /* On publish: the measurement time, realtime seconds (clock_source ros: simulated seconds);
   * <= 0 means now. On take: the sender's stamp. */
  double stamp;
  double received; /* on take: dener_dds_clock_monotonic() when taken; ignored on publish */
  double age;      /* on take: dener_dds_clock_realtime() when taken minus stamp (negative if the
                    * sender's clock is ahead; clock_source ros: see there); ignored on publish */
  uint64_t seq;    /* on take: native: the sender's sequence number, ros2: 0; ignored on publish */
} dener_dds_pose;

/* Ground: publish drone `drone`'s setpoint. Values are sent as given: NaN/Inf are refused
 * (DENER_ERR_INVALID_ARGUMENT) so that no non-finite setpoint ever leaves. */
DENER_DDS_API dener_status dener_dds_setpoint_publish(dener_dds_node* node, int32_t drone,
                                                      const dener_dds_setpoint* setpoint);

/* Proxy: take every setpoint of drone `drone` that arrived since the last call and keep the
 * newest. *fresh = 1 and *setpoint filled if there was one, else *fresh = 0 and *setpoint is
 * left as it was. */
DENER_DDS_API dener_status dener_dds_setpoint_take(dener_dds_node* node, int32_t drone, dener_dds_setpoint* setpoint,
                                                   int32_t* fresh);

/* Proxy: publish drone `drone`'s pose. Non-finite values are sent as they are (a proxy
 * reports what it measures; fault-injection tests rely on it). With mocap poses
 * (pose_source), a NamedPoseArray of that drone's body alone, stamped pose->stamp. */
DENER_DDS_API dener_status dener_dds_pose_publish(dener_dds_node* node, int32_t drone, const dener_dds_pose* pose);

/* Ground: take every pose of drone `drone` that arrived since the last call and keep the
 * newest, exactly as received (NaN included). *fresh as for dener_dds_setpoint_take. With
 * mocap poses (pose_source), the poses of drone `drone` in the NamedPoseArray messages. */
DENER_DDS_API dener_status dener_dds_pose_take(dener_dds_node* node, int32_t drone, dener_dds_pose* pose,
                                               int32_t* fresh);

/* Ground: take every pose of drone `drone` that arrived since the last call, oldest first, up
 * to cap of them, into poses[0 .. *n): the reader keeps the last DENER_DDS_POSE_HISTORY samples
 * of the topic (all writers together), so that a flood of bad samples from one writer cannot
 * hide the good ones of another between two calls, as keeping only the newest would. Samples
 * beyond cap stay for the next call. *n = 0 when none came. Samples as received (NaN
 * included); received and age as for dener_dds_pose_take. */
#define DENER_DDS_POSE_HISTORY 32
DENER_DDS_API dener_status dener_dds_pose_take_all(dener_dds_node* node, int32_t drone, dener_dds_pose* poses,
                                                   size_t cap, size_t* n);

/* Proxy with mocap poses (pose_source DENER_DDS_POSES_MOCAP): publish one NamedPoseArray, one
 * motion-capture frame of n bodies (0 .. 65535), as motion_capture_tracking does: body k is
 * named names[k] and has the pose poses[k] (x, y, z, and yaw as the quaternion of a rotation
 * about z; its other members are ignored). The header's stamp is `stamp` (realtime seconds;
 * <= 0 means now), its frame_id the node's frame_id. The names need not be the node's drones
 * (a motion-capture system reports every body it tracks): each is 1 .. 255 bytes of printable
 * ASCII. Values are sent as they are, NaN included, as dener_dds_pose_publish does. names and
 * poses may be NULL when n is 0. Errors: DENER_ERR_STATE for a node that is not a mocap proxy. */
DENER_DDS_API dener_status dener_dds_mocap_publish(dener_dds_node* node, const char* const* names,
                                                   const dener_dds_pose* poses, size_t n, double stamp);

/* ---------------------------------------------------------------------------------------------
 * Simulated time (clock_source DENER_DDS_CLOCK_ROS)
 * ------------------------------------------------------------------------------------------- */

/* Proxy with clock_source DENER_DDS_CLOCK_ROS: publish the simulated time t (seconds, finite,
 * 0 <= t < 2^31) on /clock (rt/clock, rosgraph_msgs::msg::dds_::Clock_), as a simulator does;
 * t becomes the node's time (the "now" of its stamps). Errors: DENER_ERR_INVALID_ARGUMENT for
 * t out of range, DENER_ERR_STATE for a node that is not such a proxy. */
DENER_DDS_API dener_status dener_dds_clock_publish(dener_dds_node* node, double t);

/* The node's time into *now (seconds): with DENER_DDS_CLOCK_SYSTEM dener_dds_clock_realtime()
 * (*valid = 1); with DENER_DDS_CLOCK_ROS the latest /clock value (a ground station takes what
 * arrived first) or, before any, 0 with *valid = 0. Either pointer may be NULL. */
DENER_DDS_API dener_status dener_dds_node_clock_get(dener_dds_node* node, double* now, int32_t* valid);

/* ---------------------------------------------------------------------------------------------
 * ROS 2 services (services DENER_DDS_SERVICES_CRAZYSWARM2)
 *
 * Crazyswarm2's server (crazyflie/src/crazyflie_server.cpp) offers its high-level commands as
 * ROS 2 services, fleet-wide under /all/ and per drone under /<name>/; this library speaks the
 * fleet-wide four. A ROS 2 service /S on rmw_cyclonedds is two DDS topics: requests on
 * rq/SRequest (type pkg::srv::dds_::Name_Request_), replies on rr/SReply (Name_Response_), both
 * RELIABLE, VOLATILE, KEEP_LAST 10 (rmw_qos_profile_services_default) and XCDR1. Every sample
 * begins with rmw_cyclonedds's request header, before the service's fields: a uint64 that
 * identifies the client (its request writer's DDS instance handle) and an int64 sequence number
 * (1, 2, ... per node), which the server copies into its reply; a client keeps only the replies
 * that carry its own identity. The request writer and reply reader of a client carry the QoS
 * user_data "clientid=<id>;", the server's reader and writer "serviceid=<id>;", as
 * rmw_cyclonedds's do (its server then waits up to 100 ms for the client's reply reader before
 * answering). Verified against rmw_cyclonedds's source and the published .srv files, not
 * against a live ROS 2 graph.
 *
 * Calls never block: a ground station sends a request (dener_dds_service_call) and, on later
 * calls, looks for its reply (dener_dds_service_reply_take); how long to wait is the caller's.
 * A proxy takes requests (dener_dds_service_request_take) and answers each
 * (dener_dds_service_reply_send). Per-drone services (/<name>/land ...) are not offered.
 * ------------------------------------------------------------------------------------------- */

typedef enum dener_dds_service {
  DENER_DDS_SERVICE_TAKEOFF = 0,               /* /all/takeoff: crazyflie_interfaces/srv/Takeoff */
  DENER_DDS_SERVICE_LAND = 1,                  /* /all/land: crazyflie_interfaces/srv/Land */
  DENER_DDS_SERVICE_NOTIFY_SETPOINTS_STOP = 2, /* /all/notify_setpoints_stop: .../NotifySetpointsStop */
  DENER_DDS_SERVICE_EMERGENCY = 3              /* /all/emergency: std_srvs/srv/Empty */
} dener_dds_service;
#define DENER_DDS_SERVICE_COUNT 4

/* A request. Which members a service carries: takeoff and land group_mask, height, duration;
 * notify_setpoints_stop group_mask, remain_valid_ms; emergency none (the others are ignored on
 * call and 0 on take). */
typedef struct dener_dds_service_request {
  int32_t service;          /* dener_dds_service */
  int32_t group_mask;       /* 0 .. 255 (uint8 on the wire); 0: every group */
  double height;            /* metres, finite (float32 on the wire) */
  double duration;          /* seconds, 0 <= duration < 2^31 (builtin_interfaces/Duration) */
  uint32_t remain_valid_ms; /* notify_setpoints_stop: how long the last setpoint stays valid */
  /* On take (proxy): the header's sequence number and client identity, which
   * dener_dds_service_reply_send copies into the reply; ignored on call. */
  int64_t seq;
  uint64_t client;
} dener_dds_service_request;

/* The ROS 2 name of a service ("/all/takeoff"), or NULL for a value that is not a
 * dener_dds_service. Static. */
DENER_DDS_API const char* dener_dds_service_name(int32_t service);

/* Whether service `service` can be used now: for a ground station, its request writer has
 * matched a server's reader and its reply reader a server's writer (a request sent before that
 * would be lost: the topics are VOLATILE); for a proxy, its reply writer has matched a client's
 * reader. Errors: DENER_ERR_STATE for a node without services. */
DENER_DDS_API dener_status dener_dds_service_ready_get(const dener_dds_node* node, int32_t service, int32_t* ready);

/* Ground: send request *req (its service's members checked as documented above); *seq
 * receives its sequence number. Errors: DENER_ERR_INVALID_ARGUMENT for a member out of range,
 * DENER_ERR_STATE for a proxy, a node without services, or a service not ready (nothing sent). */
DENER_DDS_API dener_status dener_dds_service_call(dener_dds_node* node, const dener_dds_service_request* req,
                                                  int64_t* seq);

/* Ground: take every reply of service `service` that arrived and keep those for this node
 * (other clients' are dropped); *replied = 1 if the reply to request seq has come (in this
 * call or an earlier one; the node remembers the last 64 per service), else 0. */
DENER_DDS_API dener_status dener_dds_service_reply_take(dener_dds_node* node, int32_t service, int64_t seq,
                                                        int32_t* replied);

/* Proxy: the oldest request not yet taken, of any service, into *req (*fresh = 1), or *fresh
 * = 0 when none is waiting (*req is left as it was). A request whose fields do not fit the ABI's
 * ranges is handed over as it came (a height that is not finite included). */
DENER_DDS_API dener_status dener_dds_service_request_take(dener_dds_node* node, dener_dds_service_request* req,
                                                          int32_t* fresh);

/* Proxy: answer request *req (as taken: its service, seq and client). The reply is only sent
 * once the service is ready (dener_dds_service_ready_get): before, DENER_ERR_STATE and nothing
 * is sent, so that a caller can try again on a later tick. */
DENER_DDS_API dener_status dener_dds_service_reply_send(dener_dds_node* node, const dener_dds_service_request* req);

/* ---------------------------------------------------------------------------------------------
 * Emergency stop and fleet status
 * ------------------------------------------------------------------------------------------- */

/* Publish an emergency stop (engaged != 0) or its release (engaged == 0). reason (may be
 * NULL) is sent in native mode only (at most 255 bytes). A node never reads its own. */
DENER_DDS_API dener_status dener_dds_estop_publish(dener_dds_node* node, int32_t engaged, const char* reason);

/* Take every emergency-stop message since the last call: *engaged = 1 if at least one engaged,
 * *released = 1 if at least one released (both 0 if none came). Either pointer may be NULL. */
DENER_DDS_API dener_status dener_dds_estop_take(dener_dds_node* node, int32_t* engaged, int32_t* released);

/* Ground, native mode: publish the fleet status: estop (0/1) and one dener_deploy_mode per
 * drone (n_modes >= n_drones, in the node's drone order). ros2 mode: DENER_ERR_STATE. */
DENER_DDS_API dener_status dener_dds_status_publish(dener_dds_node* node, int32_t estop, const int32_t* modes,
                                                    size_t n_modes);

/* Proxy, native mode: take the newest fleet status since the last call. modes (n_modes >=
 * n_drones) receives each of this node's drones' mode (-1 for a drone the status does not
 * list). *fresh as above; *estop and modes are left as they were when nothing came. ros2
 * mode: DENER_ERR_STATE. */
DENER_DDS_API dener_status dener_dds_status_take(dener_dds_node* node, int32_t* estop, int32_t* modes, size_t n_modes,
                                                 int32_t* fresh);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DENER_DDS_H */
