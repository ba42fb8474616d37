"""dener.Deployment (the dener_deploy_* C ABI): setpoints that follow from the policy, the
World's observation and the MPE update; takeoff ramps, geofence, stale poses, e-stop."""
import numpy as np
import pytest

import dener

POSES = [(-0.5, 0.2), (0.5, 0.1), (0.0, 0.5)]  # 2 pursuers, then the evader


@pytest.fixture(scope="module")
def policy(tmp_path_factory):
    world = dener.WorldConfig(n_pursuers=2, n_obstacles=1, obs_mode="local", arena_half_size=2.0)
    t = dener.Trainer(world, hidden=8, n_worlds=1, seed=4)
    path = tmp_path_factory.mktemp("deploy") / "policy.safetensors"
    t.export_policy(path)
    return dener.Policy(path)


def feed(dep, t, poses=POSES, z=0.0):
    for i, (x, y) in enumerate(poses):
        dep.set_pose(i, t, x, y, z)


def test_defaults_follow_the_policys_arena(policy):
    cfg = dener.DeployConfig(policy)
    assert (cfg.rate_hz, cfg.altitude, cfg.world_scale, cfg.max_step, cfg.horizon_steps) == (20.0, 0.5, 1.0, 0.1, 1)
    assert cfg.fence_min == (-2.0, -2.0, 0.0) and cfg.fence_max == (2.0, 2.0, 1.5)  # L = 2
    assert dener.DeployConfig().fence_min == (-1.0, -1.0, 0.0)  # without a policy: L = 1


def test_takeoff_ramp_then_the_policys_setpoint(policy):
    dep = dener.Deployment(policy, rate_hz=10, takeoff_speed=2.5, max_step=10.0)
    assert (dep.n_pursuers, dep.n_evaders, dep.n_obstacles) == (2, 1, 1)
    assert dep.status().n_mode[dener.MODE_NAMES.index("waiting")] == 2
    dep.set_obstacles([[1.0, 1.0]])
    feed(dep, 0.0)
    dep.takeoff()
    sp = dep.tick(0.0)
    held = sp  # the same array every tick (zero-copy), overwritten in place
    # z ramps at takeoff_speed / rate_hz = 0.25 per tick, x and y held at the pose.
    assert dep.modes() == ["takeoff", "takeoff"]
    np.testing.assert_allclose(sp["z"], [0.25, 0.25])
    np.testing.assert_allclose(np.c_[sp["x"], sp["y"]], POSES[:2])
    feed(dep, 0.1)
    dep.tick(0.1)
    np.testing.assert_allclose(held["z"], [0.5, 0.5])
    feed(dep, 0.2)
    sp = dep.tick(0.2)
    assert np.shares_memory(sp, held) and dep.modes() == ["chase", "chase"]
    # The setpoint is where the policy's world puts the pursuer after one step of its actor's
    # u, from the measured pose at rest (two equal poses: velocity 0): p + (accel u / m dt) dt.
    world = dener.World(policy.world_config())
    world.set_state(agent_pos=POSES, agent_vel=np.zeros((3, 2)), obstacle_pos=[[1.0, 1.0]])
    world.observations()
    cfg = world.config
    for i in range(2):
        u = policy.act(i, world.observation(i))
        expect = np.array(POSES[i]) + cfg.pursuer_accel * u / cfg.mass * cfg.dt * cfg.dt
        np.testing.assert_allclose([sp["x"][i], sp["y"][i]], expect, rtol=0, atol=1e-12)
        assert sp["z"][i] == 0.5 and sp["drone"][i] == i
        # vx, vy: (this - previous setpoint) * rate_hz.
        np.testing.assert_allclose([sp["vx"][i], sp["vy"][i]], (expect - np.array(POSES[i])) * 10, atol=1e-9)


def test_fence_and_max_step_clamp(policy):
    dep = dener.Deployment(policy, rate_hz=10, takeoff_speed=100.0, max_step=0.05, altitude=1.0)
    far = [(1.9, 1.9), (-1.9, -1.9), (0.0, 0.0)]
    feed(dep, 0.0, far)
    dep.takeoff()
    prev = None
    z = 0.0
    for k in range(30):
        feed(dep, 0.1 * k, far, z)  # drones that climb as told (the controller checks they do)
        sp = dep.tick(0.1 * k).copy()
        z = float(sp["z"][0])
        pts = np.c_[sp["x"], sp["y"], sp["z"]]
        assert np.all(pts >= np.array(dep.config.fence_min) - 1e-12)
        assert np.all(pts <= np.array(dep.config.fence_max) + 1e-12)
        if prev is not None:
            assert np.all(np.linalg.norm(pts - prev, axis=1) <= 0.05 + 1e-12)
        prev = pts
    assert prev[0, 2] == pytest.approx(1.0)  # reached the altitude in steps of 5 cm


def test_stale_poses_hold_then_land(policy):
    dep = dener.Deployment(policy, rate_hz=10, takeoff_speed=100.0, max_step=1.0)
    feed(dep, 0.0)
    dep.takeoff()
    for k in range(3):
        feed(dep, 0.1 * k)
        dep.tick(0.1 * k)
    last = dep.tick(0.2).copy()
    assert dep.modes() == ["chase", "chase"]
    dep.tick(0.2 + 0.35)  # poses now 0.35 s old > stale_hold_s 0.3
    assert dep.modes() == ["hold", "hold"]
    np.testing.assert_array_equal(dep.tick(0.6)[["x", "y", "z"]], last[["x", "y", "z"]])
    sp = dep.tick(0.2 + 1.6)  # older than stale_land_s 1.5
    assert dep.modes() == ["land", "land"] and np.all(sp["z"] < last["z"])


def test_estop_and_rejected_poses(policy):
    dep = dener.Deployment(policy)
    feed(dep, 0.0)
    dep.estop()
    dep.tick(0.0)
    assert dep.modes() == ["estop", "estop"] and dep.status().estop == 1
    with pytest.raises(dener.StateError, match="emergency stop"):
        dep.takeoff()
    dep.estop(False)
    assert dep.status().n_mode[dener.MODE_NAMES.index("landed")] == 2
    before = dep.status().poses_rejected
    with pytest.raises(dener.InvalidArgument, match="drone 0 rejected: not finite"):
        dep.set_pose(0, 1.0, np.nan, 0.0)
    with pytest.raises(dener.InvalidArgument, match="drone"):
        dep.set_pose(7, 1.0, 0.0, 0.0)
    assert dep.status().poses_rejected == before + 2
    with pytest.raises(dener.InvalidArgument, match="rate_hz"):
        dener.Deployment(policy, rate_hz=0.0)
    with pytest.raises(dener.StateError, match="close the Deployment first"):
        policy.close()
    dep.close()
