"""Deployment: exported pursuer actors flying real drones through any control stack
(dener_deploy, without DDS). Feed poses, tick at a fixed rate, send each pursuer's setpoint:

    dep = dener.Deployment(dener.Policy("policy.safetensors"), rate_hz=20, altitude=0.5)
    dep.set_pose(0, t, x, y, z)            # every drone: pursuers, then evaders
    dep.takeoff()
    sp = dep.tick(now)                     # structured array [n_pursuers]: drone, mode, x, y, z, ...

The safety rules (geofence, max step, stale-pose hold / land, e-stop) are the library's; see
dener.h. tick() writes into the Deployment's own setpoint array and returns a read-only view of
it (overwritten by the next tick).
"""
from __future__ import annotations

import ctypes as C
from typing import TYPE_CHECKING, Any, List, Optional, cast

import numpy as np

from . import _lib
from . import _records as R
from . import _structs as S
from ._arrays import address, as_input, readonly
from ._handle import OwnedHandle
from .config import _LibraryConfig

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ._arrays import StructArray
    from .trainer import Policy


MODE_NAMES = ("waiting", "takeoff", "chase", "hold", "land", "landed", "estop")  # dener_deploy_mode
SETPOINT_DTYPE = cast("np.dtype[np.void]", np.dtype(S.DeploySetpoint))  # the C struct's layout, field for field


class DeployConfig(_LibraryConfig):
    """dener_deploy_config. ``DeployConfig(policy=None, **overrides)``: the default geofence
    follows the policy's arena (L = 1 without one)."""
    _struct_name = "DeployConfig"

    def __init__(self, policy: Optional[Policy] = None, _c: Optional[C.Structure] = None, **overrides: Any) -> None:
        if _c is None:
            lib = _lib.dener_lib()
            if policy is None:
                c = S.DeployConfig()
                lib.dener_deploy_config_default(C.byref(c), C.sizeof(c))
            else:  # the defaults with the fence of the policy's arena
                c = S.sized(S.DeployConfig)
                lib.dener_policy_deploy_config_get(policy.handle, C.byref(c))
            _c = c
        super().__init__(_c=_c, **overrides)


class Deployment(OwnedHandle):
    """A controller for `policy` (a dener.Policy, kept alive and borrowed by the controller)."""

    _kind, _destroy = "Deployment", "dener_deploy_destroy"

    def __init__(self, policy: Policy, config: Optional[DeployConfig] = None, **overrides: Any) -> None:
        self._h = None
        cfg = DeployConfig(policy, **overrides) if config is None else config.copy(**overrides)
        lib = _lib.dener_lib()
        h = C.c_void_p()
        lib.dener_deploy_create(policy.handle, C.byref(cfg.c), C.byref(h))
        self._lib, self._h, self.policy, self.config = lib, h.value, policy, cfg
        policy._borrowers.add(self)
        p, e, m = C.c_int32(), C.c_int32(), C.c_int32()
        lib.dener_deploy_counts_get(self._h, C.byref(p), C.byref(e), C.byref(m))
        self.n_pursuers, self.n_evaders, self.n_obstacles = p.value, e.value, m.value
        self._setpoints = np.zeros(self.n_pursuers, dtype=SETPOINT_DTYPE)
        self._setpoints_view = readonly(self._setpoints)
        self._pose = S.DeployPose()

    def set_pose(self, drone: int, t: float, x: float, y: float, z: float = 0.0, yaw: float = 0.0) -> None:
        """The latest pose of drone `drone` (pursuers first, then evaders) at time t (seconds).
        A bad one raises InvalidArgument and is counted in status().poses_rejected."""
        p = self._pose
        p.t, p.x, p.y, p.z, p.yaw = float(t), float(x), float(y), float(z), float(yaw)
        self._lib.dener_deploy_pose_set(self.handle, int(drone), C.byref(p))

    def set_obstacles(self, xy: ArrayLike) -> None:
        """Obstacle positions [n_obstacles][2] in metres."""
        a = as_input(xy, (self.n_obstacles, 2), "xy")
        self._lib.dener_deploy_obstacles_set(self.handle, address(a), a.size)

    def takeoff(self) -> None:
        """Start flying (dener_deploy_takeoff): every waiting pursuer, and every landed one whose
        pose is fresh, takes off on the first tick at which its pose is fresh (takeoff, then
        chase at altitude). StateError while the emergency stop is engaged."""
        self._lib.dener_deploy_takeoff(self.handle)

    def land(self) -> None:
        """Land all (dener_deploy_land): takeoff, chase and hold pursuers land; pending takeoffs
        are cancelled."""
        self._lib.dener_deploy_land(self.handle)

    def estop(self, engaged: bool = True) -> None:
        """Engage (or, with engaged=False, release) the emergency stop (dener_deploy_estop):
        engaging makes every pursuer estop at once; after a release, takeoff() is needed to fly
        again (see dener.h for the modes a release leads to)."""
        self._lib.dener_deploy_estop(self.handle, 1 if engaged else 0)

    def tick(self, now: float) -> StructArray:
        """One control tick at time `now`: the setpoints of every pursuer, a structured array
        [n_pursuers] with fields drone, mode (index into MODE_NAMES), x, y, z, yaw, vx, vy."""
        self._lib.dener_deploy_tick(self.handle, float(now), address(self._setpoints), self._setpoints.size)
        return self._setpoints_view

    def status(self) -> R.DeployStatus:
        """DeployStatus(ticks, poses_accepted, poses_rejected, estop, n_mode, setpoints_rejected,
        tracking_failures) with n_mode the number of pursuers per mode, in MODE_NAMES order,
        setpoints_rejected the non-finite CHASE setpoints replaced by HOLD, and
        tracking_failures the pursuers that did not follow their setpoints (HOLD, then LAND)."""
        s = S.sized(S.DeployStatus)
        self._lib.dener_deploy_status_get(self.handle, C.byref(s))
        return R.to_record(R.DeployStatus, s)

    def modes(self) -> List[str]:
        """Each pursuer's mode name after the last tick."""
        return [MODE_NAMES[m] for m in self._setpoints["mode"]]
