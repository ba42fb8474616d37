"""dener.ParallelEnv follows PettingZoo's parallel API conventions (checked here the way
PettingZoo's parallel_api_test does, without PettingZoo) and gives the World's own numbers."""
import os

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
    env = dener.ParallelEnv(reward_terms=True, **CFG)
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
    o2, _, _, _, _ = views.step({a: np.ones(2) for a in views.agents})
    assert np.shares_memory(o["pursuer_0"], o2["pursuer_0"])  # one buffer, overwritten
    assert not o["pursuer_0"].flags.writeable


def test_bad_actions_name_the_agent():
    env = dener.ParallelEnv(**CFG)
    env.reset(seed=0)
    with pytest.raises(dener.InvalidArgument, match="missing evader_0"):
        env.step({a: np.zeros(2) for a in env.agents[:3]})
    with pytest.raises(dener.InvalidArgument, match="unknown pursuer_9"):
        env.step({**{a: np.zeros(2) for a in env.agents}, "pursuer_9": np.zeros(2)})
    with pytest.raises(dener.InvalidArgument, match=r"actions\['pursuer_1'\] = .*expected shape \(2,\)"):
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
        dener.ParallelEnv(render_mode="window")


def test_infos_are_empty_unless_reward_terms_are_asked_for():
    env = dener.ParallelEnv(**CFG)
    env.reset(seed=0)
    _, _, _, _, infos = env.step({a: np.zeros(2) for a in env.agents})
    assert infos == {a: {} for a in env.possible_agents}
    assert len({id(i) for i in infos.values()}) == len(infos)  # one dict each, never shared


def test_mpe2_aliases_are_the_world_fields():
    env = dener.ParallelEnv(num_adversaries=4, num_good=2, num_obstacles=1, max_cycles=7)
    cfg = env.world.config
    assert (cfg.n_pursuers, cfg.n_evaders, cfg.n_obstacles, cfg.episode_length) == (4, 2, 1, 7)
    with pytest.raises(dener.InvalidArgument, match="max_cycles and episode_length"):
        dener.ParallelEnv(max_cycles=7, episode_length=8)
    with pytest.raises(TypeError, match="no_such_field"):
        dener.ParallelEnv(no_such_field=1)


def test_discrete_actions_are_mpe2s_mapping():
    env, world = dener.ParallelEnv(continuous_actions=False, **CFG), dener.World(**CFG)
    assert env.action_space("pursuer_0").n == 5
    env.reset(seed=3)
    world.reset(seed=3)
    # 0 none, 1 -x, 2 +x, 3 -y, 4 +y (MPE2 simple_env._set_action)
    u_of = {0: (0, 0), 1: (-1, 0), 2: (1, 0), 3: (0, -1), 4: (0, 1)}
    for step in range(5):
        choice = [(step + i) % 5 for i in range(4)]
        obs, _, _, _, _ = env.step({a: np.int64(c) for a, c in zip(env.agents, choice)})
        world.step(np.array([u_of[c] for c in choice], dtype=float))
        for i, a in enumerate(env.possible_agents):
            np.testing.assert_array_equal(obs[a], world.observation(i))
    for bad in (5, -1, 1.5, np.array([1, 2])):
        with pytest.raises(dener.InvalidArgument, match="integer in 0 .. 4"):
            env.step({a: (bad if a == "pursuer_2" else 0) for a in env.agents})


def test_mpe2_box_actions():
    env, world = dener.ParallelEnv(actions="mpe2_box", **CFG), dener.World(**CFG)
    space = env.action_space("evader_0")
    assert space.shape == (5,) and np.all(space.low == 0) and np.all(space.high == 1)
    env.reset(seed=4)
    world.reset(seed=4)
    rng = np.random.default_rng(0)
    a = rng.uniform(0, 1, (4, 5))
    obs, _, _, _, _ = env.step(dict(zip(env.agents, a)))
    world.step(np.stack([a[:, 2] - a[:, 1], a[:, 4] - a[:, 3]], axis=1))
    np.testing.assert_array_equal(obs["evader_0"], world.observation(3))


def test_float32_spaces_and_observations():
    env = dener.ParallelEnv(dtype=np.float32, **CFG)
    obs, _ = env.reset(seed=0)
    for a in env.possible_agents:
        assert env.observation_space(a).dtype == np.float32 and obs[a].dtype == np.float32
        assert env.observation_space(a).contains(obs[a])
        assert env.action_space(a).dtype == np.float32
    assert env.state().dtype == np.float32 and env.state_space.contains(env.state())
    with pytest.raises(dener.InvalidArgument, match="dtype"):
        dener.ParallelEnv(dtype=np.int32)


def test_agent_names():
    env = dener.ParallelEnv(agent_names=("adversary", "agent"), **CFG)
    assert env.possible_agents == ["adversary_0", "adversary_1", "adversary_2", "agent_0"]
    with pytest.raises(dener.InvalidArgument, match="agent_names"):
        dener.ParallelEnv(agent_names=("only",))


def test_human_render_without_a_display_says_why(render_lib, monkeypatch):
    for var in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"):
        monkeypatch.delenv(var, raising=False)
    env = dener.ParallelEnv(render_mode="human", **CFG)
    env.reset(seed=0)
    with pytest.warns(RuntimeWarning, match="no display"):
        assert env.render() is None
    env.close()


def test_human_render_shows_the_rgb_array_image(render_lib, monkeypatch):
    pygame = __import__("pygame") if os.environ.get("CI") else pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")  # a real SDL window, without a screen
    opts = dict(width=80, height=60, margin=6)
    human = dener.ParallelEnv(render_mode="human", render_options=opts, **CFG)
    pictures = dener.ParallelEnv(render_mode="rgb_array", render_options=opts, **CFG)
    human.reset(seed=5)
    pictures.reset(seed=5)
    human.metadata = dict(human.metadata, render_fps=1000)  # don't wait out frames in a test
    for _ in range(3):
        acts = {a: np.array([0.5, -0.5]) for a in human.agents}
        human.step(acts)  # human mode renders every step, as MPE2 does
        pictures.step(acts)
    assert human.render() is None
    shown = human._window.surface_rgb()
    np.testing.assert_array_equal(shown, pictures.render())
    assert pygame.display.get_surface() is not None
    human.close()
    assert pygame.display.get_surface() is None
