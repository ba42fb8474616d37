"""World and ParallelEnv pickle, cloudpickle and deep-copy: the copy is rebuilt from the config
and the full state (positions, velocities, obstacles, step and episode counters, the seed stream,
the spaces' generators), so it continues exactly as the original: same steps, same next reset,
same sampled actions. Copy-based vectorisation (an env sent to another process) relies on it."""
import copy
import multiprocessing
import os
import pickle

import numpy as np
import pytest

import dener

CFG = dict(n_pursuers=4, n_evaders=1, n_obstacles=3, episode_length=9, protocol="knn")


def cloudpickle_or_skip():
    if os.environ.get("CI"):
        import cloudpickle  # CI installs it (scripts/install-deps.sh): a failure there
        return cloudpickle
    return pytest.importorskip("cloudpickle")


COPIERS = {
    "pickle": lambda x: pickle.loads(pickle.dumps(x)),
    "deepcopy": copy.deepcopy,
    "cloudpickle": lambda x: cloudpickle_or_skip().loads(cloudpickle_or_skip().dumps(x)),
}


def play(env, steps):
    """Observations, rewards and sampled actions of `steps` steps (resetting at episode ends)."""
    out = []
    for _ in range(steps):
        if not env.agents:
            obs, _ = env.reset()  # the next episode of the seed stream
            out.append(("reset", {a: o.copy() for a, o in obs.items()}))
        actions = {a: env.action_space(a).sample() for a in env.agents}
        obs, rewards, _, truncations, _ = env.step(actions)
        out.append((actions, {a: o.copy() for a, o in obs.items()}, rewards, truncations))
    return out


def assert_same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert type(x) is type(y)
        if isinstance(x, dict):
            assert x.keys() == y.keys()
            for k in x:
                np.testing.assert_array_equal(x[k], y[k])
        elif isinstance(x, tuple):
            assert_same(list(x), list(y))
        else:
            assert x == y


@pytest.mark.parametrize("how", sorted(COPIERS))
@pytest.mark.parametrize("kw", [{}, dict(continuous_actions=False, dtype=np.float32)], ids=["force", "discrete32"])
def test_a_copy_continues_identically(how, kw):
    env = dener.ParallelEnv(**dict(CFG, **kw))
    env.reset(seed=4)
    for a in env.possible_agents:
        env.action_space(a).seed(17)
    play(env, 13)  # mid-episode, second episode: counters and the seed stream have moved
    twin = COPIERS[how](env)
    assert twin is not env and twin.world.handle != env.world.handle
    assert twin.agents == env.agents and twin.possible_agents == env.possible_agents
    assert_same(play(twin, 25), play(env, 25))  # through two more resets
    twin.close()
    assert env.world.info().n_agents == 5  # the original has its own world


@pytest.mark.parametrize("how", sorted(COPIERS))
def test_world_copies(how):
    w = dener.World(**CFG)
    w.reset(seed=2)
    rng = np.random.default_rng(0)
    for _ in range(5):
        w.step(rng.uniform(-1, 1, (5, 2)))
    twin = COPIERS[how](w)
    assert twin.info() == w.info() and twin.config == w.config
    u = rng.uniform(-1, 1, (5, 2))
    np.testing.assert_array_equal(twin.step(u)[0], w.step(u)[0])
    np.testing.assert_array_equal(twin.reset(), w.reset())  # the same seed stream
    with pytest.raises(dener.StateError):
        w.close() or pickle.dumps(w)


def _steps_in_a_child(payload, queue):
    env = pickle.loads(payload)
    queue.put([env.step({a: np.full(2, 0.3) for a in env.agents})[1] for _ in range(3)])


def test_copy_based_vectorisation_across_processes():
    env = dener.ParallelEnv(**CFG)
    env.reset(seed=8)
    ctx = multiprocessing.get_context("spawn")  # a fresh interpreter: nothing inherited
    queue = ctx.Queue()
    child = ctx.Process(target=_steps_in_a_child, args=(pickle.dumps(env), queue))
    child.start()
    theirs = queue.get(timeout=60)
    child.join(60)
    ours = [env.step({a: np.full(2, 0.3) for a in env.agents})[1] for _ in range(3)]
    assert child.exitcode == 0 and theirs == ours
