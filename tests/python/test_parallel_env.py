"""dener.ParallelEnv follows PettingZoo's parallel API conventions (checked here the way
PettingZoo's parallel_api_test does, without PettingZoo) and gives the World's own numbers."""
import numpy as np
import pytest

import dener

CFG = dict(n_pursuers=3, n_evaders=1, n_obstacles=2, episode_length=6)


def test_agents_and_spaces():
    env = dener.ParallelEnv(**CFG)
    assert env.possible_agents == ["pursuer_0", "pursuer_1", "pursuer_2", "evader_0"]
    assert env.max_num_agents == 4 and env.unwrapped is env
    for agent in env.possible_agents:
        # The same object every time, as PettingZoo's API test requires.
        assert env.observation_space(agent) is env.observation_space(agent)
        assert env.action_space(agent) is env.action_space(agent)
        a = env.action_space(agent)
        assert a.shape == (2,) and a.dtype == np.float64
        assert np.all(a.low == -1.0) and np.all(a.high == 1.0)
    # MPE sizes: pursuer 4 + 2M + 2(A-1) + 2E = 16, evader 2 less.
    assert env.observation_space("pursuer_0").shape == (16,)
    assert env.observation_space("evader_0").shape == (14,)
    assert env.observation_spaces["evader_0"] is env.observation_space("evader_0")
    assert env.state_space.shape == (4 * 4 + 2 * 2,)
    two = dener.ParallelEnv(n_pursuers=2, n_evaders=2)
    assert two.possible_agents == ["pursuer_0", "pursuer_1", "evader_0", "evader_1"]


def test_an_episode_by_the_conventions():
    env = dener.ParallelEnv(**CFG)
    obs, infos = env.reset(seed=42)
    assert env.agents == env.possible_agents and env.num_agents == 4
    assert set(obs) == set(infos) == set(env.agents)
    for agent, o in obs.items():
        assert env.observation_space(agent).contains(o)
    for agent in env.possible_agents:
        env.action_space(agent).seed(1)
    steps = 0
    while env.agents:
        live = list(env.agents)
        actions = {a: env.action_space(a).sample() for a in live}
        obs, rewards, terminations, truncations, infos = env.step(actions)
        steps += 1
        for d in (obs, rewards, terminations, truncations, infos):
            assert set(d) == set(live)
        assert all(isinstance(r, float) for r in rewards.values())
        assert not any(terminations.values())  # no terminal states: time limits truncate
        assert all(truncations[a] == (steps == CFG["episode_length"]) for a in live)
        for a in live:
            assert env.observation_space(a).contains(obs[a])
            assert set(infos[a]["reward_terms"]) == set(dener.TERM_NAMES)
            assert sum(infos[a]["reward_terms"].values()) == pytest.approx(rewards[a], abs=1e-12)
    assert steps == CFG["episode_length"] and env.agents == []
    with pytest.raises(dener.StateError, match="call reset"):
        env.step({})
    env.reset()
    assert env.agents == env.possible_agents
    env.close()


def test_numbers_are_the_worlds():
    env = dener.ParallelEnv(**CFG)
    world = dener.World(**CFG)
    obs, _ = env.reset(seed=5)
    world.reset(seed=5)
    for i, a in enumerate(env.possible_agents):
        np.testing.assert_array_equal(obs[a], world.observation(i))
    np.testing.assert_array_equal(env.state()[:8], world.get_state().agent_pos.ravel())
    rng = np.random.default_rng(3)
    for _ in range(3):
        u = rng.uniform(-1, 1, (4, 2))
        obs, rewards, _, _, _ = env.step({a: u[i] for i, a in enumerate(env.possible_agents)})
        world.step(u)
        world_rewards = world.rewards()
        for i, a in enumerate(env.possible_agents):
            np.testing.assert_array_equal(obs[a], world.observation(i))
            assert rewards[a] == world_rewards[i]


def test_actions_are_clipped_to_the_space():
    env, world = dener.ParallelEnv(**CFG), dener.World(**CFG)
    env.reset(seed=1)
    world.reset(seed=1)
    big = np.array([5.0, -7.0])
    obs, _, _, _, _ = env.step({a: big for a in env.agents})
    world.step(np.tile([1.0, -1.0], (4, 1)))
    np.testing.assert_array_equal(obs["pursuer_0"], world.observation(0))


def test_observations_are_copies_unless_asked_otherwise():
    env = dener.ParallelEnv(**CFG)
    first, _ = env.reset(seed=2)
    kept = first["pursuer_0"].copy()
    env.step({a: np.ones(2) for a in env.agents})
    np.testing.assert_array_equal(first["pursuer_0"], kept)  # a replay buffer's obs survives
    views = dener.ParallelEnv(copy_observations=False, **CFG)
    o, _ = views.reset(seed=2)
    assert np.shares_memory(o["pursuer_0"], views.world.observations())
    assert not o["pursuer_0"].flags.writeable


def test_bad_actions_name_the_agent():
    env = dener.ParallelEnv(**CFG)
    env.reset(seed=0)
    with pytest.raises(dener.InvalidArgument, match="missing evader_0"):
        env.step({a: np.zeros(2) for a in env.agents[:3]})
    with pytest.raises(dener.InvalidArgument, match="unknown pursuer_9"):
        env.step({**{a: np.zeros(2) for a in env.agents}, "pursuer_9": np.zeros(2)})
    with pytest.raises(dener.InvalidArgument, match=r"actions\['pursuer_1'\] has shape \(3,\)"):
        env.step({a: np.zeros(3 if a == "pursuer_1" else 2) for a in env.agents})


def test_render(render_lib):
    env = dener.ParallelEnv(render_mode="rgb_array", render_options=dict(width=80, height=60, margin=6), **CFG)
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (60, 80, 3) and img.dtype == np.uint8
    assert img.std() > 0  # something is drawn
    with pytest.warns(UserWarning, match="render_mode"):
        assert dener.ParallelEnv(**CFG).render() is None
    with pytest.raises(dener.InvalidArgument, match="render_mode"):
        dener.ParallelEnv(render_mode="human")
