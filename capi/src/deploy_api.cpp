// The C ABI of the deployment controller (dener::core::Deployment).
#include <cmath>
#include <memory>
#include <string>

#include "convert.hpp"
#include "dener/core/deploy.hpp"
#include "guard.hpp"
#include "handles.hpp"

using dener::capi::guard;
using dener::capi::require_not_null;
namespace core = dener::core;

struct dener_deploy {
  std::unique_ptr<core::Deployment> d;
};

namespace {

// dener_deploy_status grew twice: 0.1 ended before setpoints_rejected, the abi/ baseline (and
// every caller built against 0.2) before tracking_failures; both stay accepted.
constexpr dener::boundary::EarlierSizes kDeployStatusSizes{offsetof(dener_deploy_status, setpoints_rejected),
                                                           offsetof(dener_deploy_status, tracking_failures)};

size_t status_size(const dener_deploy_status* status) {
  return dener::capi::output_size(status, kDeployStatusSizes, "status");
}

static_assert(DENER_DEPLOY_MODE_COUNT == core::kDeployModes, "deploy mode count differs between C ABI and core");
static_assert(DENER_DEPLOY_ESTOP == static_cast<int>(core::DeployMode::estop), "deploy modes differ");
static_assert(DENER_DEPLOY_LANDED == static_cast<int>(core::DeployMode::landed), "deploy modes differ");


core::Deployment& deploy_of(dener_deploy* d) {
  require_not_null(d, "deploy");
  return *d->d;
}
const core::Deployment& deploy_of(const dener_deploy* d) {
  require_not_null(d, "deploy");
  return *d->d;
}

}  // namespace

extern "C" {

DENER_API dener_status dener_deploy_config_default(dener_deploy_config* cfg, size_t struct_size) {
  return guard(__func__, [&] {
    dener::capi::write_default(cfg, struct_size, dener::capi::kDeployConfigV1Size,
                               dener::capi::to_c(core::default_deploy_config(1.0)));
  });
}

DENER_API dener_status dener_policy_deploy_config_get(const dener_policy* policy, dener_deploy_config* cfg) {
  return guard(__func__, [&] {
    require_not_null(policy, "policy");
    const size_t size = dener::capi::output_size(cfg, dener::capi::kDeployConfigV1Size, "cfg");
    const double l = policy->p.world_config().arena_half_size;
    dener::capi::write_sized(cfg, dener::capi::to_c(core::default_deploy_config(l)), size);
  });
}

DENER_API dener_status dener_deploy_create(dener_policy* policy, const dener_deploy_config* cfg, dener_deploy** out) {
  if (out) *out = nullptr;
  return guard(__func__, [&] {
    require_not_null(out, "out");
    require_not_null(policy, "policy");
    const core::DeployConfig c =
        dener::capi::from_c(cfg, core::default_deploy_config(policy->p.world_config().arena_half_size));
    *out = new dener_deploy{std::make_unique<core::Deployment>(policy->p, c)};
  });
}

DENER_API void dener_deploy_destroy(dener_deploy* deploy) { delete deploy; }

DENER_API dener_status dener_deploy_counts_get(const dener_deploy* deploy, int32_t* n_pursuers, int32_t* n_evaders,
                                           int32_t* n_obstacles) {
  return guard(__func__, [&] {
    const core::Deployment& d = deploy_of(deploy);
    if (n_pursuers) *n_pursuers = d.n_pursuers();
    if (n_evaders) *n_evaders = d.n_evaders();
    if (n_obstacles) *n_obstacles = d.n_obstacles();
  });
}

DENER_API dener_status dener_deploy_pose_set(dener_deploy* deploy, int32_t drone, const dener_deploy_pose* pose) {
  return guard(__func__, [&] {
    core::Deployment& d = deploy_of(deploy);
    require_not_null(pose, "pose");
    d.set_pose(drone, core::DronePose{pose->t, pose->x, pose->y, pose->z, pose->yaw});
  });
}

DENER_API dener_status dener_deploy_obstacles_set(dener_deploy* deploy, const double* xy, size_t n) {
  return guard(__func__, [&] {
    core::Deployment& d = deploy_of(deploy);
    if (d.n_obstacles() > 0) require_not_null(xy, "xy");
    d.set_obstacles(xy, n);
  });
}

DENER_API dener_status dener_deploy_takeoff(dener_deploy* deploy) {
  return guard(__func__, [&] { deploy_of(deploy).takeoff(); });
}

DENER_API dener_status dener_deploy_land(dener_deploy* deploy) {
  return guard(__func__, [&] { deploy_of(deploy).land(); });
}

DENER_API dener_status dener_deploy_estop(dener_deploy* deploy, int32_t engaged) {
  return guard(__func__, [&] { deploy_of(deploy).estop(engaged != 0); });
}

DENER_API dener_status dener_deploy_tick(dener_deploy* deploy, double now, dener_deploy_setpoint* setpoints,
                                         size_t n_setpoints) {
  // No allocation on the success path: core ticks into its own setpoints (sized at create),
  // which are copied out field by field; messages are built only on errors.
  return guard(__func__, [&] {
    core::Deployment& d = deploy_of(deploy);
    require_not_null(setpoints, "setpoints");
    dener::capi::require_capacity(n_setpoints, static_cast<size_t>(d.n_pursuers()), "setpoints");
    d.tick(now, d.scratch(), d.scratch_size());
    const core::DeploySetpoint* s = d.scratch();
    for (int32_t i = 0; i < d.n_pursuers(); ++i) {
      dener_deploy_setpoint& o = setpoints[i];
      o.drone = s[i].drone;
      o.mode = static_cast<int32_t>(s[i].mode);
      o.x = s[i].x;
      o.y = s[i].y;
      o.z = s[i].z;
      o.yaw = s[i].yaw;
      o.vx = s[i].vx;
      o.vy = s[i].vy;
    }
  });
}

DENER_API dener_status dener_deploy_status_get(const dener_deploy* deploy, dener_deploy_status* status) {
  return guard(__func__, [&] {
    const core::Deployment& d = deploy_of(deploy);
    const size_t size = status_size(status);
    const core::DeployStatus s = d.status();
    dener_deploy_status o{};
    o.ticks = s.ticks;
    o.poses_accepted = s.poses_accepted;
    o.poses_rejected = s.poses_rejected;
    o.estop = s.estop ? 1 : 0;
    for (int k = 0; k < DENER_DEPLOY_MODE_COUNT; ++k) o.n_mode[k] = s.n_mode[static_cast<size_t>(k)];
    o.setpoints_rejected = s.setpoints_rejected;
    o.tracking_failures = s.tracking_failures;
    dener::capi::write_sized(status, o, size);
  });
}

}  // extern "C"
