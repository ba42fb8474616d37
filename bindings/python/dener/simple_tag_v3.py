"""MPE2's simple_tag_v3, on dener: the same constructor, agent names, spaces, dynamics and
reward, so code written for ``from mpe2 import simple_tag_v3`` runs with
``from dener import simple_tag_v3`` (and ~100x faster):

    env = simple_tag_v3.parallel_env(num_good=1, num_adversaries=3, num_obstacles=2, max_cycles=25,
                                     continuous_actions=False, render_mode=None)

What it sets on dener.ParallelEnv: reward_mode "mpe" (simple_tag's unshaped reward), protocol
"none", integration "mpe2" (position first, with the old velocity, as MPE2's core.py),
float32 spaces and observations, agents "adversary_i" then "agent_i", and MPE2's actions:
Discrete(5), or with continuous_actions=True MPE2's Box(0, 1, (5,)). Further keywords are
dener WorldConfig fields (e.g. protocol="knn" to add a network).

Not reproduced: MPE2's own reset draws (its np_random; dener's seed stream gives other, equally
distributed, positions), its state() layout (dener's is positions, velocities, obstacles),
curriculum, dynamic_rescaling, terminate_on_success, num_*_neighbors and benchmark_data.
"""
from __future__ import annotations

from typing import Any, Optional

from .parallel_env import ParallelEnv

MPE2_WORLD = {"reward_mode": "mpe", "protocol": "none", "integration": "mpe2"}


def parallel_env(num_good: int = 1, num_adversaries: int = 3, num_obstacles: int = 2, max_cycles: int = 25,
                 continuous_actions: bool = False, render_mode: Optional[str] = None,
                 **world_fields: Any) -> ParallelEnv:
    """A ParallelEnv set up as MPE2's simple_tag_v3.parallel_env (see the module docstring)."""
    fields = dict(MPE2_WORLD, **world_fields)
    env = ParallelEnv(render_mode=render_mode, actions="mpe2_box" if continuous_actions else "discrete",
                      dtype="float32", agent_names=("adversary", "agent"), num_good=num_good,
                      num_adversaries=num_adversaries, num_obstacles=num_obstacles, max_cycles=max_cycles,
                      **fields)
    env.metadata = dict(env.metadata, name="dener_simple_tag_v3")
    return env


def env(**kwargs: Any) -> Any:
    """The AEC form, as MPE2's simple_tag_v3.env: PettingZoo's parallel_to_aec of parallel_env
    (needs PettingZoo)."""
    try:
        from pettingzoo.utils.conversions import parallel_to_aec
    except ImportError as e:
        raise ImportError("simple_tag_v3.env() is PettingZoo's AEC wrapper of parallel_env(): "
                          "PettingZoo is not importable (%s); parallel_env() works without it" % e) from e
    return parallel_to_aec(parallel_env(**kwargs))


raw_env = env
