"""dener.World against independent expectations: the MPE reference trajectories, the physics
and reward formulas of the README, brute-force networks, and the C ABI called directly."""

import numpy as np
import pytest

import dener


def make_reference_world(case, k):
    return dener.World(
        n_pursuers=case["n_pursuers"], n_evaders=case["n_evaders"], n_obstacles=case["n_obstacles"],
        dt=k["dt"], damping=k["damping"], contact_force=k["contact_force"], contact_margin=k["contact_margin"],
        mass=k["mass"], pursuer_radius=k["pursuer"]["radius"], pursuer_accel=k["pursuer"]["accel"],
        pursuer_max_speed=k["pursuer"]["max_speed"], evader_radius=k["evader"]["radius"],
        evader_accel=k["evader"]["accel"], evader_max_speed=k["evader"]["max_speed"],
        obstacle_radius=k["obstacle"]["radius"], obs_mode="mpe", reward_mode="mpe")


@pytest.mark.parametrize("index", range(24))
def test_reproduces_the_mpe_reference(mpe_reference, index):
    case = mpe_reference["cases"][index]
    w = make_reference_world(case, mpe_reference["constants"])
    init = case["initial"]
    w.set_state(init["agents_pos"], init["agents_vel"], init["landmarks_pos"] or None)
    exp = case["expected"]
    for t, u in enumerate(case["u"]):
        obs, rewards = w.step(u)
        state = w.get_state()
        np.testing.assert_allclose(state.agent_pos, exp["agents_pos"][t], rtol=0, atol=1e-9, err_msg="step %d" % t)
        np.testing.assert_allclose(state.agent_vel, exp["agents_vel"][t], rtol=0, atol=1e-9, err_msg="step %d" % t)
        np.testing.assert_allclose(rewards, exp["reward_mpe_unshaped"][t], rtol=0, atol=1e-9)
        for i, o in enumerate(exp["obs_mpe"][t]):
            assert w.obs_dims[i] == len(o)
            np.testing.assert_allclose(w.observation(i), o, rtol=0, atol=1e-9)
            assert np.all(obs[i, len(o):] == 0.0), "padding must be zero"


def test_defaults_are_the_documented_ones():
    w = dener.World()
    info = w.info()
    # simple_tag: 3 pursuers, 1 evader, 2 obstacles; obs sizes 4 + 2M + 2(A-1) + 2E, evader 2 less.
    assert (info.n_pursuers, info.n_evaders, info.n_obstacles, info.n_agents) == (3, 1, 2, 4)
    assert (info.obs_dim_pursuer, info.obs_dim_evader, info.obs_stride) == (16, 14, 16)
    assert (info.action_dim, info.n_reward_terms, info.episode_length) == (2, 5, 25)
    assert list(w.obs_dims) == [16, 16, 16, 14]
    cfg = w.config
    assert (cfg.pursuer_radius, cfg.pursuer_accel, cfg.pursuer_max_speed) == (0.075, 3.0, 1.0)
    assert (cfg.evader_radius, cfg.evader_accel, cfg.evader_max_speed) == (0.05, 4.0, 1.3)
    assert (cfg.dt, cfg.damping, cfg.contact_force, cfg.contact_margin) == (0.1, 0.25, 100.0, 1e-3)
    assert (cfg.protocol, cfg.knn_k, cfg.reward_mode, cfg.obs_mode) == ("knn", 2, "dener", "mpe")
    assert cfg.np_weights == (1.0, 0.7, 0.4)


def test_keyword_overrides_and_enums_by_name():
    w = dener.World(n_pursuers=10, n_obstacles=3, protocol="cr", obs_mode="local", local_k_agents=4,
                    np_weights=[1, 0.5, 0.25])
    cfg = w.config
    assert (cfg.n_pursuers, cfg.n_obstacles, cfg.protocol, cfg.obs_mode) == (10, 3, "cr", "local")
    # The names map onto dener.h's enum values in the C struct itself.
    assert (cfg.c.protocol, cfg.c.obs_mode) == (1, 1)  # DENER_PROTOCOL_CR, DENER_OBS_LOCAL
    assert cfg.np_weights == (1.0, 0.5, 0.25)
    # Local observation: 4 + 3 K_o + 3 K_a + 5, the same for every agent whatever N is.
    assert list(w.obs_dims) == [4 + 3 * 3 + 3 * 4 + 5] * 11
    # A config object and overrides on top of it; the original is not changed.
    base = dener.WorldConfig(n_pursuers=5)
    w2 = dener.World(base, n_evaders=2)
    assert (w2.n_pursuers, w2.n_evaders, base.n_evaders) == (5, 2, 1)


def test_free_flight_follows_the_mpe_update():
    # One pursuer and one evader far apart, no obstacles: no contact, so per step
    # v <- v (1 - damping) + accel u / mass dt, |v| clamped to max_speed, then p <- p + v dt.
    w = dener.World(n_pursuers=1, n_obstacles=0)
    cfg = w.config
    pos = np.array([[-3.0, 0.0], [3.0, 1.0]])
    vel = np.array([[0.2, -0.1], [0.0, 0.5]])
    w.set_state(pos, vel)
    accel = np.array([cfg.pursuer_accel, cfg.evader_accel])
    max_speed = np.array([cfg.pursuer_max_speed, cfg.evader_max_speed])
    for u in ([[0.5, 0.25], [-0.3, 0.1]], [[2.0, 2.0], [1.0, -1.0]], [[0.0, 0.0], [0.0, 0.0]]):
        u = np.array(u)
        vel = vel * (1 - cfg.damping) + (accel[:, None] * u) / cfg.mass * cfg.dt
        speed = np.linalg.norm(vel, axis=1)
        vel = np.where((speed > max_speed)[:, None], vel * (max_speed / speed)[:, None], vel)
        pos = pos + vel * cfg.dt
        w.step(u)
        s = w.get_state()
        np.testing.assert_allclose(s.agent_vel, vel, rtol=0, atol=1e-12)
        np.testing.assert_allclose(s.agent_pos, pos, rtol=0, atol=1e-12)
    assert w.info().steps == 3


def test_outputs_are_the_worlds_own_buffers_and_c_writes_into_them(raw):
    w = dener.World(n_pursuers=4)
    w.reset(seed=7)
    obs = w.observations()
    rewards, terms, state = w.rewards(), w.reward_terms(), w.get_state()
    held = [obs, rewards, terms, state.agent_pos, state.agent_vel]
    before = [a.copy() for a in held]
    w.step(np.full((w.n_agents, 2), 0.7))
    after = [w.observations(), w.rewards(), w.reward_terms(), *w.get_state()[:2]]
    for old, new, snapshot in zip(held, after, before):
        # The same memory, returned again: no per-call array and no copy ...
        assert np.shares_memory(old, new)
        assert old.__array_interface__["data"][0] == new.__array_interface__["data"][0]
        # ... and the arrays returned before the step now show the step's values: C wrote there.
        assert not np.array_equal(old, snapshot)
        assert not old.flags.writeable  # a view the user cannot scribble on
    # What the wrapper returns is what the C ABI gives a separate, fresh buffer.
    fresh = np.zeros((w.n_agents, w.obs_stride))
    raw.dener_world_observe(w.handle, fresh.ctypes.data, fresh.size)
    np.testing.assert_array_equal(obs, fresh)
    fresh_r = np.zeros(w.n_agents)
    raw.dener_world_rewards_get(w.handle, fresh_r.ctypes.data, fresh_r.size)
    np.testing.assert_array_equal(rewards, fresh_r)
    # An observation starts with the agent's own velocity and position (dener.h).
    np.testing.assert_array_equal(obs[:, 0:2], state.agent_vel)
    np.testing.assert_array_equal(obs[:, 2:4], state.agent_pos)


def test_reset_is_seeded_and_draws_inside_the_arena():
    w = dener.World(n_pursuers=20, n_obstacles=10, arena_half_size=2.0)
    a = w.reset(seed=11).copy()
    s = w.get_state()
    assert np.all(np.abs(s.agent_pos) <= 2.0) and np.all(np.abs(s.obstacle_pos) <= 0.9 * 2.0)
    assert np.all(s.agent_vel == 0.0)
    assert w.info().episode == 0 and w.info().steps == 0
    w.step(np.zeros((w.n_agents, 2)))
    np.testing.assert_array_equal(w.reset(seed=11), a)
    assert not np.array_equal(w.reset(seed=12), a)
    w.reset()
    assert w.info().episode == 1
    assert not np.array_equal(w.observations(), a)


def test_reward_terms_match_the_table_i_formulas():
    w = dener.World(n_pursuers=6, n_obstacles=2, np_semantics="shortest", hops=3)
    cfg = w.config
    w.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(5):
        _, rewards = w.step(rng.uniform(-1, 1, (w.n_agents, 2)))
        terms = w.reward_terms()
        np.testing.assert_allclose(terms.sum(axis=1), rewards, rtol=0, atol=1e-12)
        s = w.get_state()
        bound, collision, capture, distance, network = terms.T
        assert np.all(bound <= 0) and np.all(collision <= 0)
        # B = -sum over axes of min(exp(5(|x| - L)), cap), the paper's bounding term.
        expect_b = -np.minimum(np.exp(5 * (np.abs(s.agent_pos) - cfg.arena_half_size)), cfg.bound_cap).sum(axis=1)
        np.testing.assert_allclose(bound, expect_b, rtol=1e-12, atol=1e-12)
        # -DR_P = -w_distance * distance to the nearest evader (pursuers); 0 for evaders.
        p, e = s.agent_pos[:w.n_pursuers], s.agent_pos[w.n_pursuers:]
        d = np.linalg.norm(p[:, None, :] - e[None, :, :], axis=2).min(axis=1)
        np.testing.assert_allclose(distance[:w.n_pursuers], -cfg.w_distance * d, rtol=1e-12, atol=1e-12)
        assert np.all(distance[w.n_pursuers:] == 0) and np.all(network[w.n_pursuers:] == 0)
        # shortest R^NP: c_h for the fewest hops h <= 3 to an evader along the network.
        offsets, indices = w.neighbours()
        for i in range(w.n_pursuers):
            h = hops_to_evader(offsets, indices, i, w.n_pursuers, 3)
            assert network[i] == pytest.approx(0.0 if h is None else cfg.np_weights[h - 1])


def hops_to_evader(offsets, indices, start, n_pursuers, max_hops):
    frontier, seen = {start}, {start}
    for h in range(1, max_hops + 1):
        nxt = {int(j) for i in frontier for j in indices[offsets[i]:offsets[i + 1]]} - seen
        if any(j >= n_pursuers for j in nxt):
            return h
        seen |= nxt
        frontier = nxt
    return None


def brute_force_knn(pos, k):
    n = len(pos)
    out = []
    for i in range(n):
        d = np.linalg.norm(pos - pos[i], axis=1)
        others = sorted((d[j], j) for j in range(n) if j != i)  # ties by lower index
        out.append([j for _, j in others[:k]])
    return out


def test_knn_and_cr_networks_match_brute_force():
    rng = np.random.default_rng(5)
    pos = rng.uniform(-1, 1, (9, 2))
    for protocol in ("knn", "cr", "none"):
        w = dener.World(n_pursuers=8, n_obstacles=0, protocol=protocol, knn_k=3, d_cr=0.6)
        w.set_state(agent_pos=pos)
        offsets, indices = w.neighbours()
        assert offsets.shape == (10,) and offsets[0] == 0 and offsets[-1] == len(indices)
        for i in range(9):
            got = list(indices[offsets[i]:offsets[i + 1]])
            if protocol == "knn":
                expect = brute_force_knn(pos, 3)[i]  # increasing distance
            elif protocol == "cr":
                d = np.linalg.norm(pos - pos[i], axis=1)
                expect = [j for j in range(9) if j != i and d[j] <= 0.6]  # increasing index
            else:
                expect = []
            assert got == expect, (protocol, i)
        stats = w.network_stats()
        assert stats.n_edges == len(indices)
        assert stats.mean_degree == pytest.approx(len(indices) / 9)
        reach = [hops_to_evader(offsets, indices, i, 8, 3) is not None for i in range(8)]
        assert stats.reach_share == pytest.approx(np.mean(reach))


def test_network_buffer_grows_for_dense_networks():
    # Everyone in range of everyone: n (n - 1) edges, more than the initial index buffer.
    w = dener.World(n_pursuers=30, n_obstacles=0, protocol="cr", d_cr=100.0)
    offsets, indices = w.neighbours()
    assert len(indices) == 31 * 30
    assert list(indices[offsets[5]:offsets[6]]) == [j for j in range(31) if j != 5]


def test_metrics_from_positions():
    w = dener.World(n_pursuers=3, n_obstacles=0)
    cfg = w.config
    touching = cfg.pursuer_radius + cfg.evader_radius - 0.01
    pos = np.array([[touching, 0.0], [1.0, 0.0], [0.0, -2.0], [0.0, 0.0]])
    w.set_state(agent_pos=pos)
    m = w.metrics()
    d = np.linalg.norm(pos[:3] - pos[3], axis=1)
    assert (m.dist_min, m.dist_mean, m.dist_max) == pytest.approx((d.min(), d.mean(), d.max()))
    assert m.captures == 1


def test_set_state_round_trip_and_rejections():
    w = dener.World()
    rng = np.random.default_rng(1)
    pos, vel, obst = rng.normal(size=(4, 2)), rng.normal(size=(4, 2)), rng.normal(size=(2, 2))
    w.set_state(pos, vel, obst)
    s = w.get_state()
    np.testing.assert_array_equal(s.agent_pos, pos)
    np.testing.assert_array_equal(s.agent_vel, vel)
    np.testing.assert_array_equal(s.obstacle_pos, obst)
    w.set_state(agent_vel=np.zeros((4, 2)))  # the other parts are kept
    np.testing.assert_array_equal(w.get_state().agent_pos, pos)
    with pytest.raises(dener.InvalidArgument, match=r"agent_pos has shape \(3, 2\), expected \(4, 2\)"):
        w.set_state(agent_pos=np.zeros((3, 2)))
    bad = pos.copy()
    bad[2, 1] = np.nan
    with pytest.raises(dener.InvalidArgument, match=r"dener_world_state_set: agent_pos\[5\] is not finite"):
        w.set_state(agent_pos=bad)
    np.testing.assert_array_equal(w.get_state().agent_pos, pos)  # nothing changed
    with pytest.raises(dener.InvalidArgument, match=r"dener_world_step: actions\[0\] is not finite"):
        w.step(np.full((4, 2), np.inf))
    assert w.info().steps == 0


def test_closed_world_is_an_error_not_a_crash():
    w = dener.World()
    w.close()
    w.close()
    with pytest.raises(dener.StateError, match="closed"):
        w.observations()
    with dener.World() as w2:
        assert w2.n_agents == 4
    with pytest.raises(dener.StateError):
        w2.step(np.zeros((4, 2)))
