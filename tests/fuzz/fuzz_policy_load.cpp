// fuzz_policy_load: the policy file reader (dener_policy_load: safetensors header JSON, the
// world config in it, the actors' tensors) and what a loaded policy drives: dener_policy_act on
// observations made from the input's last bytes, and a deploy controller
// (dener_policy_deploy_config_get, dener_deploy_create) ticked with poses made from them.
// The whole input is the file, so seeds are policy files and mutations stay file-shaped.
// Asserts: when a call returns DENER_OK, every action and setpoint it wrote is finite
// (and an action lies in [-1, 1]); anything else is a finding (abort).
#include <algorithm>
#include <vector>

#include "fuzz_common.hpp"

using namespace dener_fuzz;

namespace {

// Big enough for any agent's observation of a world a fuzzer-sized file can describe; a larger
// one is DENER_ERR_BUFFER_TOO_SMALL, which is fine.
constexpr size_t kObsCap = 1 << 16;

void act_some(dener_policy* policy, const dener_world_config& wc, Input& in) {
  static std::vector<double> obs(kObsCap);
  for (size_t i = 0; i < obs.size(); ++i) obs[i] = in.left() ? in.finite_double(2.0) : 0.01 * static_cast<double>(i % 97);
  const int32_t n_agents = wc.n_pursuers + wc.n_evaders;
  for (int32_t k = 0; k < 4; ++k) {
    const int32_t agent = k < 3 ? std::min(k, n_agents - 1) : in.int_in(-2, n_agents + 1);
    double u[2] = {7.0, 7.0};
    if (dener_policy_act(policy, agent, obs.data(), obs.size(), u, 2) != DENER_OK) continue;
    for (double v : u) {
      require_finite(v, "dener_policy_act returned DENER_OK with a non-finite action");
      if (v < -1.0 || v > 1.0) finding("dener_policy_act returned DENER_OK with an action outside [-1, 1]");
    }
  }
}

void deploy_some(dener_policy* policy, Input& in) {
  dener_deploy_config dc{};
  dc.struct_size = sizeof dc;
  if (dener_policy_deploy_config_get(policy, &dc) != DENER_OK) return;
  dener_deploy* d = nullptr;
  if (dener_deploy_create(policy, &dc, &d) != DENER_OK) return;
  int32_t np = 0, ne = 0, no = 0;
  must(dener_deploy_counts_get(d, &np, &ne, &no), "dener_deploy_counts_get");
  std::vector<dener_deploy_setpoint> sp(static_cast<size_t>(np));
  const int32_t n_drones = std::min(np + ne, 64);
  double now = 0.0;
  for (int tick = 0; tick < 6; ++tick) {
    for (int32_t i = 0; i < n_drones; ++i) {
      dener_deploy_pose p{now, in.finite_double(dc.fence_max[0]), in.finite_double(dc.fence_max[1]),
                          0.5 * (dc.fence_min[2] + dc.fence_max[2]), 0.0};
      (void)dener_deploy_pose_set(d, i, &p);
    }
    if (tick == 0) (void)dener_deploy_takeoff(d);
    if (dener_deploy_tick(d, now, sp.data(), sp.size()) == DENER_OK)
      for (const dener_deploy_setpoint& s : sp)
        for (double v : {s.x, s.y, s.z, s.yaw, s.vx, s.vy})
          require_finite(v, "dener_deploy_tick returned DENER_OK with a non-finite setpoint");
    now += 1.0 / dc.rate_hz;
  }
  dener_deploy_destroy(d);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = write_file("policy.safetensors", data, size);
  dener_policy* policy = nullptr;
  if (dener_policy_load(path.c_str(), &policy) != DENER_OK) {
    if (policy != nullptr) finding("dener_policy_load failed but set *out");
    return 0;
  }
  dener_world_config wc{};
  wc.struct_size = sizeof wc;
  must(dener_policy_world_config_get(policy, &wc), "dener_policy_world_config_get");
  if (dener_world_config_validate(&wc) != DENER_OK) finding("a loaded policy's world config is invalid", dener_last_error());
  // The observations and poses come from the input's tail (the tensors' bytes, mostly).
  const size_t tail = std::min<size_t>(size, 512);
  Input in(data + size - tail, tail);
  act_some(policy, wc, in);
  deploy_some(policy, in);
  dener_policy_destroy(policy);
  return 0;
}
