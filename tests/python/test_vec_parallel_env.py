"""dener.VecParallelEnv: num_envs worlds batched in C, arrays in and out, the same numbers as that
many ParallelEnvs stepped from the same states, same-step autoreset, zero-copy float64."""
import numpy as np
import pytest

import dener

CFG = dict(n_pursuers=3, n_evaders=1, n_obstacles=2, episode_length=5)


def singles_like(venv, **kw):
    """One ParallelEnv per env of venv, set to its worlds' current states."""
    envs = []
    for e in range(venv.num_envs):
        env = dener.ParallelEnv(**dict(CFG, **kw))
        env.reset(seed=0)
        s = venv.vecenv.world(e).get_state()
        env.world.set_state(s.agent_pos, s.agent_vel, s.obstacle_pos)
        envs.append(env)
    return envs


def test_same_numbers_as_parallel_envs():
    venv = dener.VecParallelEnv(num_envs=4, n_threads=2, **CFG)
    obs, infos = venv.reset(seed=3)
    assert obs.shape == (4, 4, venv.obs_stride) and infos == {}
    assert venv.possible_agents == ["pursuer_0", "pursuer_1", "pursuer_2", "evader_0"]
    assert venv.observation_space("evader_0").shape == (int(venv.obs_dims[3]),)
    singles = singles_like(venv)
    rng = np.random.default_rng(1)
    for step in range(1, 4):
        u = rng.uniform(-1.5, 1.5, (4, 4, 2))  # clipped to the box, as ParallelEnv does
        obs, rewards, terminations, truncations, _ = venv.step(u)
        assert not obs.flags.writeable and rewards.shape == (4, 4)
        assert terminations.dtype == truncations.dtype == np.bool_ and not terminations.any()
        for e, env in enumerate(singles):
            o, r, _, _, _ = env.step({a: u[e, i] for i, a in enumerate(env.possible_agents)})
            for i, a in enumerate(env.possible_agents):
                np.testing.assert_array_equal(obs[e, i, :o[a].shape[0]], o[a])
                assert rewards[e, i] == r[a]


def test_same_step_autoreset_and_final_observation():
    venv = dener.VecParallelEnv(num_envs=2, **CFG)
    venv.reset(seed=0)
    zeros = np.zeros((2, 4, 2))
    for step in range(1, CFG["episode_length"] + 1):
        obs, _, _, truncations, infos = venv.step(zeros)
        assert truncations.all() == (step == CFG["episode_length"]) and truncations.any() == truncations.all()
    final = infos["final_observation"]
    assert not np.array_equal(final, obs)  # obs is the next episode's first, final the last one
    assert venv.vecenv.world(0).info().steps == 0
    assert infos["reward_terms"].shape == (2, 4, 5)


def test_discrete_float32_and_bad_actions():
    venv = dener.VecParallelEnv(num_envs=3, continuous_actions=False, dtype=np.float32, **CFG)
    obs, _ = venv.reset(seed=2)
    assert obs.dtype == np.float32
    singles = singles_like(venv, continuous_actions=False, dtype=np.float32)
    a = np.array([[0, 1, 2, 3], [4, 3, 2, 1], [1, 1, 4, 4]])
    obs, _, _, _, _ = venv.step(a)
    assert obs.dtype == np.float32
    for e, env in enumerate(singles):
        o, _, _, _, _ = env.step({ag: a[e, i] for i, ag in enumerate(env.possible_agents)})
        np.testing.assert_array_equal(obs[e, 0, :o["pursuer_0"].shape[0]], o["pursuer_0"])
    with pytest.raises(dener.InvalidArgument, match="expected \\(3, 4\\)"):
        venv.step(np.zeros((3, 4, 2)))
    with pytest.raises(dener.InvalidArgument, match="0 .. 4"):
        venv.step(np.full((3, 4), 5))
    with pytest.raises(dener.InvalidArgument, match="0 .. 4"):
        venv.step(np.full((3, 4), 1.5))  # refused, not truncated to 1
    venv.close()


def test_results_do_not_depend_on_threads():
    out = []
    for threads in (1, 2):
        venv = dener.VecParallelEnv(num_envs=6, n_threads=threads, n_pursuers=10, protocol="knn", episode_length=7)
        venv.reset(seed=9)
        rng = np.random.default_rng(0)
        for _ in range(10):
            obs, rewards, _, _, _ = venv.step(rng.uniform(-1, 1, (6, 11, 2)))
        out.append((obs.copy(), rewards.copy()))
    np.testing.assert_array_equal(out[0][0], out[1][0])
    np.testing.assert_array_equal(out[0][1], out[1][1])
