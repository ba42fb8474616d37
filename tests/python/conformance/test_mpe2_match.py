"""dener.simple_tag_v3 against MPE2's simple_tag_v3 (unmodified, from ../shared/thirdparty): from
the same state (MPE2's reset, copied into dener) and the same actions through both APIs, the
observations and rewards agree to 1e-6 (float32) over whole episodes, for 3+1+2 and 10+1+3, with
discrete and continuous actions. With the openai integration order they must not agree: the
test of the option itself."""
import numpy as np
import pytest
from mpe2 import simple_tag_v3 as mpe2_tag

import dener

SIZES = {"3+1+2": (3, 1, 2), "10+1+3": (10, 1, 3)}


def mpe2_state(penv):
    """MPE2's positions and velocities (agents: adversaries then good agents, as dener's pursuers
    then evaders) and its landmarks' positions."""
    world = penv.unwrapped.world
    pos = np.array([a.state.p_pos for a in world.agents])
    vel = np.array([a.state.p_vel for a in world.agents])
    obstacles = np.array([lm.state.p_pos for lm in world.landmarks]).reshape(-1, 2)
    return pos, vel, obstacles


def run_both(sizes, continuous, seed, integration="mpe2", episodes=2, max_cycles=25):
    """Largest |difference| of observations and of rewards over `episodes` episodes."""
    n_adv, n_good, n_obs = sizes
    kw = dict(num_good=n_good, num_adversaries=n_adv, num_obstacles=n_obs, max_cycles=max_cycles,
              continuous_actions=continuous)
    ref = mpe2_tag.parallel_env(**kw)
    env = dener.simple_tag_v3.parallel_env(integration=integration, **kw)
    assert env.possible_agents == ref.possible_agents
    rng = np.random.default_rng(seed)
    worst_obs = worst_rew = 0.0
    steps = 0
    for episode in range(episodes):
        ref.reset(seed=seed * 100 + episode)
        env.reset(seed=0)
        pos, vel, obstacles = mpe2_state(ref)
        vel = rng.uniform(-0.5, 0.5, vel.shape)  # a moving start, so the two orders differ at once
        for a, v in zip(ref.unwrapped.world.agents, vel):
            a.state.p_vel = v.copy()
        env.world.set_state(pos, vel, obstacles)
        while ref.agents:
            if continuous:
                actions = {a: rng.uniform(0, 1, 5).astype(np.float32) for a in ref.agents}
            else:
                actions = {a: np.int64(rng.integers(5)) for a in ref.agents}
            r_obs, r_rew, r_term, r_trunc, _ = ref.step(actions)
            d_obs, d_rew, d_term, d_trunc, _ = env.step(actions)
            steps += 1
            assert set(d_obs) == set(r_obs) and d_trunc == r_trunc and d_term == r_term
            for a in r_obs:
                assert d_obs[a].dtype == r_obs[a].dtype == np.float32 and d_obs[a].shape == r_obs[a].shape
                worst_obs = max(worst_obs, float(np.max(np.abs(d_obs[a].astype(np.float64) - r_obs[a]))))
                worst_rew = max(worst_rew, abs(d_rew[a] - r_rew[a]))
        assert not env.agents
    assert steps == episodes * max_cycles
    return worst_obs, worst_rew


@pytest.mark.parametrize("continuous", [False, True], ids=["discrete", "continuous"])
@pytest.mark.parametrize("size", sorted(SIZES))
def test_matches_mpe2_over_whole_episodes(size, continuous):
    worst_obs, worst_rew = run_both(SIZES[size], continuous, seed=7)
    print("%s %s: max |obs diff| %.2e, max |reward diff| %.2e" % (size, continuous, worst_obs, worst_rew))
    assert worst_obs <= 1e-6
    assert worst_rew <= 1e-6


def test_the_openai_order_is_a_different_world():
    worst_obs, _ = run_both(SIZES["3+1+2"], False, seed=7, integration="openai", episodes=1)
    assert worst_obs > 1e-3
