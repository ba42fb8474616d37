// Writes the committed binary seeds of tests/fuzz/corpus/<target>/: small policy and
// checkpoint files of the tests' tiny world (hidden 4), serialized DDS samples of every type
// fuzz_dds_samples reads, and a real run.json. Run it by hand after a format change:
//   build/fuzz/tests/fuzz/fuzz_make_seeds tests/fuzz/corpus
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "fuzz_common.hpp"

#ifdef DENER_FUZZ_WITH_DDS
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include "dener_native.h"
#include "dener_ros2.h"
#endif

using namespace dener_fuzz;
namespace fs = std::filesystem;

namespace {

fs::path g_out;

void put(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path d = g_out / target;
  fs::create_directories(d);
  std::ofstream f(d / name, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) finding("could not write a seed", (d / name).c_str());
  std::printf("%s/%s: %zu bytes\n", target.c_str(), name.c_str(), bytes.size());
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

dener_trainer* small_trainer(int32_t n_worlds) {
  dener_world_config w = tiny_world();
  dener_trainer_config t = tiny_trainer();
  t.hidden = 4;
  t.layers = 1;
  t.batch_size = 4;
  t.learning_starts = 10;
  t.replay_capacity = 40;
  t.update_every = 5;
  t.n_worlds = n_worlds;
  dener_trainer* tr = nullptr;
  must(dener_trainer_create(&w, &t, &tr), "dener_trainer_create");
  return tr;
}

void files() {
  const fs::path tmp = scratch_dir();
  dener_trainer* tr = small_trainer(1);
  must(dener_trainer_export_policy(tr, (tmp / "p.safetensors").c_str()), "export");
  put("fuzz_policy_load", "tiny_untrained.safetensors", slurp(tmp / "p.safetensors"));
  must(dener_trainer_save(tr, (tmp / "c0.safetensors").c_str(), 1), "save");
  put("fuzz_checkpoint_load", "tiny_fresh.safetensors", slurp(tmp / "c0.safetensors"));
  must(dener_trainer_train(tr, 3, nullptr, nullptr), "train");  // 30 transitions, updates from 10
  must(dener_trainer_save(tr, (tmp / "c1.safetensors").c_str(), 1), "save");
  put("fuzz_checkpoint_load", "tiny_trained_replay.safetensors", slurp(tmp / "c1.safetensors"));
  must(dener_trainer_save(tr, (tmp / "c2.safetensors").c_str(), 0), "save");
  put("fuzz_checkpoint_load", "tiny_trained_noreplay.safetensors", slurp(tmp / "c2.safetensors"));
  must(dener_trainer_export_policy(tr, (tmp / "p1.safetensors").c_str()), "export");
  put("fuzz_policy_load", "tiny_trained.safetensors", slurp(tmp / "p1.safetensors"));
  dener_trainer_destroy(tr);

  // A local-observation policy with two worlds' trainer.
  dener_world_config w = tiny_world();
  w.obs_mode = DENER_OBS_LOCAL;
  w.local_k_agents = 1;
  w.local_k_obstacles = 1;
  dener_trainer_config t = tiny_trainer();
  t.hidden = 4;
  t.layers = 1;
  t.share_pursuers = 1;
  must(dener_trainer_create(&w, &t, &tr), "dener_trainer_create");
  must(dener_trainer_export_policy(tr, (tmp / "p2.safetensors").c_str()), "export");
  put("fuzz_policy_load", "tiny_local_shared.safetensors", slurp(tmp / "p2.safetensors"));
  dener_trainer_destroy(tr);

  // A real run directory's run.json, before and after a resumed session, with its metrics.csv.
  const fs::path run = tmp / "run";
  fs::remove_all(run);
  dener_world_config rw = tiny_world();
  dener_trainer_config rt = tiny_trainer();
  rt.hidden = 4;
  dener_run_config rc{};
  must(dener_run_config_default(&rc, sizeof rc), "dener_run_config_default");
  rc.episodes = 4;
  rc.checkpoint_every = 2;
  rc.eval_episodes = 1;
  dener_run* r = nullptr;
  must(dener_run_create(run.c_str(), &rw, &rt, &rc, "{\"command\": \"fuzz seed\"}", &r), "dener_run_create");
  put("fuzz_run_json", "new_run.json", slurp(run / "run.json"));
  must(dener_run_train(r, 2, nullptr, nullptr), "dener_run_train");
  dener_run_destroy(r);
  must(dener_run_open(run.c_str(), nullptr, nullptr, &r), "dener_run_open");
  must(dener_run_train(r, 0, nullptr, nullptr), "dener_run_train");
  dener_run_destroy(r);
  put("fuzz_run_json", "resumed_run.json", slurp(run / "run.json"));
  put("fuzz_run_json", "resumed_run_with_metrics", slurp(run / "run.json") + "\n#metrics.csv\n" + slurp(run / "metrics.csv"));
}

#ifdef DENER_FUZZ_WITH_DDS
// One sample as on the wire: the selector byte of fuzz_dds_samples, the encapsulation header
// (CDR_LE or CDR2_LE), the data.
void sample(const std::string& name, uint8_t selector, const dds_topic_descriptor_t& desc, const void* s, bool xcdr2) {
  dds_ostream_t os{};
  dds_ostream_init(&os, 0, xcdr2 ? DDS_DATA_REPRESENTATION_XCDR2 : DDS_DATA_REPRESENTATION_XCDR1);
  dds_stream_write(&os, static_cast<const char*>(s), desc.m_ops);
  std::string bytes(1, static_cast<char>(selector));
  bytes += std::string("\x00", 1) + (xcdr2 ? "\x07" : "\x01") + std::string("\x00\x00", 2);
  bytes.append(reinterpret_cast<const char*>(os.m_buffer), os.m_index);
  dds_ostream_fini(&os);
  put("fuzz_dds_samples", name, bytes);
}

void dds_samples() {
  char cf1[] = "cf1", cf2[] = "cf2", world[] = "world", why[] = "operator";
  dener_msg_Pose pose{};
  pose.drone = cf1;
  pose.seq = 7;
  pose.stamp_ns = 1800000000LL * 1000000000LL;
  pose.x = 0.25;
  pose.y = -0.5;
  pose.z = 0.4;
  pose.yaw = 0.1;
  sample("native_pose", 0, dener_msg_Pose_desc, &pose, false);
  sample("native_pose_xcdr2", 0, dener_msg_Pose_desc, &pose, true);
  geometry_msgs_msg_dds__PoseStamped_ ps{};
  ps.header.stamp.sec = 1800000000;
  ps.header.stamp.nanosec = 500000000;
  ps.header.frame_id = world;
  ps.pose.position.x = 0.3;
  ps.pose.position.y = 0.2;
  ps.pose.position.z = 0.5;
  ps.pose.orientation.z = 0.0499792;
  ps.pose.orientation.w = 0.99875;
  sample("ros2_pose", 1, geometry_msgs_msg_dds__PoseStamped__desc, &ps, false);
  dener_msg_Setpoint sp{};
  sp.drone = cf2;
  sp.seq = 3;
  sp.stamp_ns = 1800000000LL * 1000000000LL;
  sp.x = 0.1;
  sp.y = 0.2;
  sp.z = 0.5;
  sp.vx = 0.3;
  sp.mode = 2;
  sample("native_setpoint", 2, dener_msg_Setpoint_desc, &sp, false);
  crazyflie_interfaces_msg_dds__Position_ pos{};
  pos.header.stamp.sec = 1800000000;
  pos.header.frame_id = world;
  pos.x = 0.1f;
  pos.y = 0.2f;
  pos.z = 0.5f;
  pos.yaw = 10.0f;
  sample("ros2_position", 3, crazyflie_interfaces_msg_dds__Position__desc, &pos, false);
  crazyflie_interfaces_msg_dds__FullState_ fsm{};
  fsm.header.stamp.sec = 1800000000;
  fsm.header.frame_id = world;
  fsm.pose.position.z = 0.5;
  fsm.pose.orientation.w = 1.0;
  fsm.twist.linear.x = 0.2;
  sample("ros2_full_state", 4, crazyflie_interfaces_msg_dds__FullState__desc, &fsm, false);
  dener_msg_EmergencyStop es{};
  es.seq = 1;
  es.engaged = true;
  es.reason = why;
  sample("native_estop", 5, dener_msg_EmergencyStop_desc, &es, false);
  std_msgs_msg_dds__Bool_ b{};
  b.data = true;
  sample("ros2_estop", 6, std_msgs_msg_dds__Bool__desc, &b, false);
  dener_msg_DroneStatus list[2] = {};
  list[0].drone = cf1;
  list[0].mode = 2;
  list[1].drone = cf2;
  list[1].mode = 3;
  dener_msg_FleetStatus fs_msg{};
  fs_msg.seq = 2;
  fs_msg.estop = false;
  fs_msg.drones._maximum = fs_msg.drones._length = 2;
  fs_msg.drones._buffer = list;
  sample("native_fleet_status", 7, dener_msg_FleetStatus_desc, &fs_msg, false);
  // motion_capture_tracking's NamedPoseArray: cf1 and an unknown body; /clock.
  motion_capture_tracking_interfaces_msg_dds__NamedPose_ bodies[2] = {};
  char body7[] = "body_7";
  bodies[0].name = cf1;
  bodies[0].pose.position.x = 0.25;
  bodies[0].pose.position.z = 0.5;
  bodies[0].pose.orientation.w = 1.0;
  bodies[1].name = body7;
  bodies[1].pose.orientation.w = 1.0;
  motion_capture_tracking_interfaces_msg_dds__NamedPoseArray_ frame{};
  frame.header.stamp.sec = 1800000000;
  frame.header.frame_id = world;
  frame.poses._maximum = frame.poses._length = 2;
  frame.poses._buffer = bodies;
  sample("ros2_mocap", 8, motion_capture_tracking_interfaces_msg_dds__NamedPoseArray__desc, &frame, false);
  rosgraph_msgs_msg_dds__Clock_ clock{};
  clock.clock.sec = 42;
  clock.clock.nanosec = 500000000;
  sample("ros2_clock", 9, rosgraph_msgs_msg_dds__Clock__desc, &clock, false);
}
#endif

// Structured inputs (fuzz_world, fuzz_deploy): a zero byte picks the default of a field, so
// short runs of zeros are the defaults; a few patterns beside them.
void structured() {
  put("fuzz_world", "defaults", std::string(64, '\0'));
  std::string s(64, '\0');
  for (int i = 0; i < 160; ++i) s += static_cast<char>((i * 37) & 0xff);  // operations
  put("fuzz_world", "defaults_stepping", s);
  std::string l = s;
  l[0] = 4;    // 3 pursuers
  l[1] = 3;    // 2 evaders
  l[17] = 3;   // obs_mode local, if the doubles before kept their defaults
  put("fuzz_world", "variant_stepping", l);
  put("fuzz_deploy", "defaults", std::string(96, '\0'));
  std::string d(200, '\0');
  for (size_t i = 16; i < d.size(); i += 5) {
    d[i] = static_cast<char>(i % 8);  // op
  }
  put("fuzz_deploy", "ops", d);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR   (tests/fuzz/corpus)\n", argv[0]);
    return 2;
  }
  g_out = argv[1];
  files();
#ifdef DENER_FUZZ_WITH_DDS
  dds_samples();
#endif
  structured();
  fs::remove_all(scratch_dir());
  return 0;
}
