// fuzz_deploy: the deploy controller (dener_deploy_*) of a valid tiny policy (untrained actors
// of the tests' tiny world, exported once per process) with a deploy config, obstacles, poses
// (any doubles, any time stamps) and tick times from the input, interleaved with takeoff, land
// and emergency stop.
// Asserts: every setpoint of a tick that returned DENER_OK is finite; the ones a drone flies
// (TAKEOFF, CHASE, HOLD, LAND) lie inside the geofence [fence_min, fence_max]; a drone in ESTOP
// never reports CHASE; the status counters never go down.
#include <vector>

#include "fuzz_common.hpp"

using namespace dener_fuzz;

namespace {

dener_policy* g_policy = nullptr;

double field(Input& in, double def) {
  const uint8_t sel = in.byte();
  if (sel < 128) return def;
  if (sel < 200) return def * std::ldexp(1.0, in.int_in(-6, 6)) * (1.0 + static_cast<double>(in.raw<int8_t>()) / 128.0);
  if (sel < 220) return in.finite_double(1.0);
  if (sel < 240) return in.extreme_double();
  return in.any_double();
}

dener_deploy_config make_config(Input& in) {
  dener_deploy_config c{};
  c.struct_size = sizeof c;
  must(dener_policy_deploy_config_get(g_policy, &c), "dener_policy_deploy_config_get");
  c.rate_hz = field(in, c.rate_hz);
  c.altitude = field(in, c.altitude);
  c.world_scale = field(in, c.world_scale);
  for (double& v : c.fence_min) v = field(in, v);
  for (double& v : c.fence_max) v = field(in, v);
  c.max_step = field(in, c.max_step);
  c.stale_hold_s = field(in, c.stale_hold_s);
  c.stale_land_s = field(in, c.stale_land_s);
  c.takeoff_speed = field(in, c.takeoff_speed);
  c.land_speed = field(in, c.land_speed);
  c.pose_margin = field(in, c.pose_margin);
  c.horizon_steps = in.byte() < 200 ? 1 : in.int_in(-1, 1001);
  return c;
}

void check_tick(const dener_deploy_config& c, const std::vector<dener_deploy_setpoint>& sp) {
  for (const dener_deploy_setpoint& s : sp) {
    for (double v : {s.x, s.y, s.z, s.yaw, s.vx, s.vy})
      require_finite(v, "dener_deploy_tick gave DENER_OK and a non-finite setpoint");
    const bool flown = s.mode == DENER_DEPLOY_TAKEOFF || s.mode == DENER_DEPLOY_CHASE || s.mode == DENER_DEPLOY_HOLD ||
                       s.mode == DENER_DEPLOY_LAND;
    if (!flown) continue;
    const double xyz[3] = {s.x, s.y, s.z};
    for (int k = 0; k < 3; ++k)
      if (xyz[k] < c.fence_min[k] || xyz[k] > c.fence_max[k]) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "drone %d mode %d axis %d: %.17g outside [%.17g, %.17g]", s.drone, s.mode, k,
                      xyz[k], c.fence_min[k], c.fence_max[k]);
        finding("dener_deploy_tick gave DENER_OK and a flown setpoint outside the geofence", buf);
      }
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  must(dener_policy_load(tiny_policy_path().c_str(), &g_policy), "dener_policy_load (tiny policy)");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Input in(data, size);
  const dener_deploy_config c = make_config(in);
  dener_deploy* d = nullptr;
  if (dener_deploy_create(g_policy, &c, &d) != DENER_OK) {
    if (d != nullptr) finding("dener_deploy_create failed but set *out");
    return 0;
  }
  int32_t np = 0, ne = 0, no = 0;
  must(dener_deploy_counts_get(d, &np, &ne, &no), "dener_deploy_counts_get");
  std::vector<dener_deploy_setpoint> sp(static_cast<size_t>(np));
  std::vector<double> obstacles(2 * static_cast<size_t>(no));
  dener_deploy_status prev{};
  prev.struct_size = sizeof prev;
  must(dener_deploy_status_get(d, &prev), "dener_deploy_status_get");
  double now = 0.0;
  for (int op = 0; op < 96 && in.left(); ++op) {
    switch (in.byte() % 8) {
      case 0:
      case 1:
      case 2: {  // a pose: mostly near the fence and the clock, sometimes anything
        const int32_t drone = in.byte() < 240 ? in.int_in(0, np + ne - 1) : in.int_in(-2, np + ne + 2);
        const bool wild = in.byte() >= 224;
        dener_deploy_pose p{};
        p.t = wild ? in.any_double() : now - in.finite_double(0.2);
        p.x = wild ? in.any_double() : in.finite_double(c.fence_max[0]);
        p.y = wild ? in.any_double() : in.finite_double(c.fence_max[1]);
        p.z = wild ? in.any_double() : 0.5 * (c.fence_min[2] + c.fence_max[2]) + in.finite_double(0.5);
        p.yaw = wild ? in.any_double() : in.finite_double(3.0);
        (void)dener_deploy_pose_set(d, drone, &p);
        break;
      }
      case 3:
      case 4: {  // a tick, mostly one period later
        const uint8_t sel = in.byte();
        const double t = sel < 200 ? now + 1.0 / c.rate_hz : sel < 240 ? now + in.finite_double(2.0) : in.any_double();
        if (dener_deploy_tick(d, t, sp.data(), sp.size()) == DENER_OK) {
          check_tick(c, sp);
          now = t;
        }
        break;
      }
      case 5:
        (void)dener_deploy_takeoff(d);
        break;
      case 6: {
        const uint8_t sel = in.byte();
        if (sel < 64) (void)dener_deploy_land(d);
        else if (sel < 128) (void)dener_deploy_estop(d, in.flag() ? 1 : 0);
        else {
          for (double& v : obstacles) v = in.byte() < 240 ? in.finite_double(c.fence_max[0]) : in.any_double();
          (void)dener_deploy_obstacles_set(d, obstacles.data(), obstacles.size());
        }
        break;
      }
      default: {
        dener_deploy_status s{};
        s.struct_size = sizeof s;
        must(dener_deploy_status_get(d, &s), "dener_deploy_status_get");
        if (s.ticks < prev.ticks || s.poses_accepted < prev.poses_accepted || s.poses_rejected < prev.poses_rejected ||
            s.setpoints_rejected < prev.setpoints_rejected || s.tracking_failures < prev.tracking_failures)
          finding("a dener_deploy_status counter went down");
        int32_t total = 0;
        for (int32_t m : s.n_mode) total += m;
        if (total != np) finding("dener_deploy_status n_mode does not add up to n_pursuers");
        if (s.estop && s.n_mode[DENER_DEPLOY_CHASE] != 0) finding("a pursuer is in CHASE while the emergency stop is engaged");
        prev = s;
        break;
      }
    }
  }
  dener_deploy_destroy(d);
  return 0;
}
