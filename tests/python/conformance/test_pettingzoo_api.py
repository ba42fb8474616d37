"""PettingZoo's own conformance checks (pettingzoo.test, unmodified, from ../shared/thirdparty)
on dener.ParallelEnv, its AEC form (parallel_to_aec) and dener.simple_tag_v3: on the default
config and on 10 pursuers with kNN."""
import sys
import warnings

import gymnasium
import numpy as np
import pettingzoo
import pytest
from pettingzoo.test import (api_test, max_cycles_test, parallel_api_test, parallel_seed_test, render_test,
                             seed_test)
from pettingzoo.test.state_test import state_test
from pettingzoo.utils.conversions import parallel_to_aec

import dener

CONFIGS = {"default": {}, "10_pursuers_knn": dict(n_pursuers=10, n_obstacles=3, protocol="knn")}


@pytest.fixture(params=sorted(CONFIGS), ids=sorted(CONFIGS))
def make(request):
    """A factory of ParallelEnvs of one config, taking extra keywords (render_mode, ...)."""
    return lambda **kw: dener.ParallelEnv(**dict(CONFIGS[request.param], **kw))


@pytest.fixture(autouse=True)
def quiet():
    # The checks warn about infinite observation bounds and uneven observation sizes: true of
    # simple_tag too, and not failures.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        yield


def test_it_is_a_pettingzoo_parallel_env_with_gymnasium_spaces(make):
    env = make()
    assert isinstance(env, pettingzoo.ParallelEnv)
    for agent in env.possible_agents:
        assert isinstance(env.observation_space(agent), gymnasium.spaces.Box)
        assert isinstance(env.action_space(agent), gymnasium.spaces.Box)
    assert isinstance(env.state_space, gymnasium.spaces.Box)
    assert dener.spaces.GYMNASIUM and dener.Box is gymnasium.spaces.Box
    assert gymnasium.spaces.flatdim(env.observation_space(env.possible_agents[0])) == \
        env.observation_space(env.possible_agents[0]).shape[0]


def test_parallel_api(make):
    parallel_api_test(make(), num_cycles=200)


def test_parallel_seed(make):
    parallel_seed_test(lambda: make())


def test_aec_api(make):
    api_test(parallel_to_aec(make()), num_cycles=200)


def test_aec_seed(make):
    seed_test(lambda: parallel_to_aec(make()))


def test_state(make):
    state_test(parallel_to_aec(make()), make())


def test_render_rgb_array_and_human_without_display(make, monkeypatch):
    # No display here: "human" must still construct, render() returns None and says why once.
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.delenv("SDL_VIDEODRIVER", raising=False)
    render_test(lambda render_mode=None: parallel_to_aec(make(render_mode=render_mode)))


def test_render_human_with_a_window(make, monkeypatch):
    # SDL's dummy video driver: a real pygame window without a screen, so the whole human path runs.
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    render_test(lambda render_mode=None: parallel_to_aec(make(render_mode=render_mode)))


class _ModuleOf:
    """A module-like object exposing parallel_env / env, as max_cycles_test wants."""

    def __init__(self, make):
        self.parallel_env = make
        self.env = lambda **kw: parallel_to_aec(make(**kw))


def test_max_cycles(make):
    max_cycles_test(_ModuleOf(make))


def test_max_cycles_of_simple_tag_v3():
    max_cycles_test(dener.simple_tag_v3)


@pytest.mark.parametrize("continuous", [False, True])
def test_simple_tag_v3_passes_the_same_checks(continuous):
    make = lambda **kw: dener.simple_tag_v3.parallel_env(continuous_actions=continuous, **kw)  # noqa: E731
    env = make()
    assert isinstance(env.action_space("adversary_0"),
                      gymnasium.spaces.Box if continuous else gymnasium.spaces.Discrete)
    parallel_api_test(make(), num_cycles=100)
    parallel_seed_test(make)
    api_test(dener.simple_tag_v3.env(continuous_actions=continuous), num_cycles=100)
    seed_test(lambda: dener.simple_tag_v3.env(continuous_actions=continuous))
    state_test(dener.simple_tag_v3.env(continuous_actions=continuous), make())
