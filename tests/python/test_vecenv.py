"""dener.VecEnv: zero-copy step buffers, agreement with standalone Worlds stepped through the
other half of the C ABI, done / auto-reset semantics, thread-count independence."""
import numpy as np
import pytest

import dener

CFG = dict(n_pursuers=3, n_obstacles=2, episode_length=5, protocol="knn")


def actions(rng, env):
    return rng.uniform(-1, 1, (env.n_worlds, env.n_agents, 2))


def test_shapes_and_zero_copy_buffers():
    env = dener.VecEnv(n_worlds=3, n_threads=1, **CFG)
    obs0 = env.reset(seed=1)
    assert obs0.shape == (3, 4, env.obs_stride)
    rng = np.random.default_rng(0)
    r1 = env.step(actions(rng, env))
    assert r1.rewards.shape == (3, 4) and r1.terms.shape == (3, 4, 5)
    assert r1.done.shape == (3,) and r1.done.dtype == np.bool_ and r1.final_obs.shape == obs0.shape
    held = [a.copy() for a in r1]
    r2 = env.step(actions(rng, env))
    for old, new, snap in zip(r1, r2, held):
        assert np.shares_memory(old, new)
        assert old.__array_interface__["data"][0] == new.__array_interface__["data"][0]
    # The arrays from the first step now hold the second step's values: written in place.
    for i in (0, 1, 2, 4):  # obs, rewards, terms, final_obs (done is all False both times)
        assert not np.array_equal(r1[i], held[i])
    assert np.shares_memory(obs0, r2.obs)
    np.testing.assert_allclose(r2.terms.sum(axis=2), r2.rewards, rtol=0, atol=1e-12)


def test_matches_standalone_worlds_stepped_with_the_same_actions():
    env = dener.VecEnv(n_worlds=2, n_threads=2, **CFG)
    env.reset(seed=3)
    # Standalone copies of each world's start state.
    solo = []
    for b in range(2):
        s = env.world(b).get_state()
        w = dener.World(**CFG)
        w.set_state(s.agent_pos, s.agent_vel, s.obstacle_pos)
        solo.append(w)
    rng = np.random.default_rng(1)
    for t in range(1, CFG["episode_length"] + 1):
        a = actions(rng, env)
        r = env.step(a)
        for b, w in enumerate(solo):
            obs, rewards = w.step(a[b])
            np.testing.assert_array_equal(r.final_obs[b], obs)
            np.testing.assert_array_equal(r.rewards[b], rewards)
            np.testing.assert_array_equal(r.terms[b], w.reward_terms())
            assert r.done[b] == (t == CFG["episode_length"])
            if t < CFG["episode_length"]:
                np.testing.assert_array_equal(r.obs[b], obs)
    # After the auto-reset the returned observation is the new episode's first, which is what
    # the borrowed world shows now, and not the end of the old one.
    for b in range(2):
        np.testing.assert_array_equal(r.obs[b], env.world(b).observations())
        assert not np.array_equal(r.obs[b], r.final_obs[b])
        assert env.world(b).info().steps == 0


def test_without_auto_reset_the_episode_end_is_returned():
    env = dener.VecEnv(n_worlds=2, n_threads=1, auto_reset=False, **CFG)
    env.reset(seed=0)
    for _ in range(CFG["episode_length"]):
        r = env.step(np.zeros((2, env.n_agents, 2)))
    assert list(r.done) == [True, True]
    np.testing.assert_array_equal(r.obs, r.final_obs)
    assert env.world(0).info().steps == CFG["episode_length"]


def trajectory(n_threads, seed):
    env = dener.VecEnv(n_worlds=4, n_threads=n_threads, **CFG)
    out = [env.reset(seed=seed).copy()]
    rng = np.random.default_rng(2)
    for _ in range(12):  # crosses two auto-resets
        r = env.step(actions(rng, env))
        out += [r.obs.copy(), r.rewards.copy()]
    return out


def test_bit_identical_whatever_the_thread_count_and_seeded():
    a, b = trajectory(1, 9), trajectory(2, 9)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    c = trajectory(1, 10)
    assert not np.array_equal(a[0], c[0])
    assert not np.array_equal(a[0][0], a[0][1])  # world b has its own stream


def test_invalid_actions_step_nothing():
    env = dener.VecEnv(n_worlds=2, n_threads=1, **CFG)
    env.reset(seed=0)
    before = env.world(1).get_state().agent_pos.copy()
    with pytest.raises(dener.InvalidArgument, match=r"actions has shape \(2, 4\), expected \(2, 4, 2\)"):
        env.step(np.zeros((2, 4)))
    bad = np.zeros((2, env.n_agents, 2))
    bad[1, 2, 0] = np.nan
    with pytest.raises(dener.InvalidArgument, match="dener_vecenv_step: .*not finite"):
        env.step(bad)
    np.testing.assert_array_equal(env.world(1).get_state().agent_pos, before)
    assert env.world(0).info().steps == 0


def test_borrowed_worlds_state_set_and_lifetime():
    env = dener.VecEnv(n_worlds=2, n_threads=1, **CFG)
    w = env.world(1)
    assert env.world(1) is w
    pos = np.arange(8, dtype=float).reshape(4, 2) / 10
    w.set_state(agent_pos=pos)
    np.testing.assert_array_equal(env.world(1).get_state().agent_pos, pos)
    with pytest.raises(dener.InvalidArgument, match="b = 2"):
        env.world(2)
    env.close()
    with pytest.raises(dener.StateError, match="VecEnv that is closed"):
        w.get_state()
