"""Policy evaluation, the paper's Table II measure, by the library (dener_policy_evaluate):

    report = dener.Policy("run/policy.safetensors").evaluate(episodes=100, seed=12345,
                                                             per_episode=True)
    report.dist_mean_mean, report.dist_mean_std, report.capture_rate
    report.per_episode["dist_mean"]          # one value per episode (episode k: seed + k)

Episode k starts from World.reset(seed + k); every agent acts with its deterministic actor on its
own observation; per-step distances and network statistics are averaged over each episode's
steps, then summarised over episodes (mean, population standard deviation). The numbers are
those `dener eval` prints, to the last bit.

Ctrl-C stops an evaluation between episodes (KeyboardInterrupt once the C call has returned),
as in Trainer.train; so does a `progress(episode, episodes)` callback returning True
(StateError), and an exception it raises is raised again after the C call.
"""
from __future__ import annotations

import ctypes as C
import dataclasses
import numbers
from typing import TYPE_CHECKING, Any, Dict, Optional, Union, cast

import numpy as np

from . import _structs as S
from ._arrays import address
from ._episodes import call_with_progress
from .config import WorldConfig
from .errors import InvalidArgument
from .world import World

if TYPE_CHECKING:
    from ._arrays import StructArray
    from ._episodes import ProgressCallback
    from .trainer import Policy

EPISODE_DTYPE = cast("np.dtype[np.void]", np.dtype(S.EvalEpisode))  # dener_eval_episode, field for field
_SUMMARY_FIELDS = [f for f, _ in S.EvalReport._fields_ if f != "struct_size"]


@dataclasses.dataclass(frozen=True)
class EvalReport:
    """dener_eval_report's fields (see dener.h: *_mean and *_std over episodes, capture_rate in
    [0, 1], seconds) and, when asked for, per_episode: a structured array [episodes] of
    EPISODE_DTYPE (dist_min, dist_mean, dist_max, captures, mean_degree, reach_share), row k
    the episode from seed + k; per_episode["dist_min"] is that column as a float64 array."""
    episodes: int
    seed: int
    steps_per_episode: int
    dist_min_mean: float
    dist_min_std: float
    dist_mean_mean: float
    dist_mean_std: float
    dist_max_mean: float
    dist_max_std: float
    capture_rate: float
    captures_mean: float
    captures_std: float
    mean_degree_mean: float
    mean_degree_std: float
    reach_share_mean: float
    reach_share_std: float
    seconds: float
    per_episode: Optional[StructArray] = None


def _integer(value: Any, name: str, lo: int, hi: int) -> int:
    """value as an int in [lo, hi]: ctypes would wrap one outside its field's range silently."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidArgument("%s = %r must be an integer" % (name, value))
    if not lo <= int(value) <= hi:
        raise InvalidArgument("%s = %d is outside [%d, %d]" % (name, value, lo, hi))
    return int(value)


def _world_arg(world: Union[World, WorldConfig, Dict[str, Any], None]) -> Optional[WorldConfig]:
    if world is None:
        return None
    if isinstance(world, World):
        return world.config
    return WorldConfig._coerce(world, {})


def evaluate(policy: Policy, episodes: int = 100, seed: int = 12345,
             world: Union[World, WorldConfig, Dict[str, Any], None] = None, per_episode: bool = False,
             progress: Optional[ProgressCallback] = None) -> EvalReport:
    """Policy.evaluate(...): the evaluation of `policy` by dener_policy_evaluate (see there)."""
    lib = policy._lib
    cfg = S.EvalConfig()
    lib.dener_eval_config_default(C.byref(cfg), C.sizeof(cfg))
    cfg.episodes = _integer(episodes, "episodes", -2**63, 2**63 - 1)  # the library checks 1 .. 1e8
    cfg.seed = _integer(seed, "seed", 0, 2**64 - 1)
    wcfg = _world_arg(world)
    report = S.sized(S.EvalReport)
    rows = np.zeros(max(cfg.episodes, 0) if per_episode and cfg.episodes <= 10**8 else 0, dtype=EPISODE_DTYPE)
    call_with_progress(
        lambda c_poll: lib.dener_policy_evaluate(policy.handle, None if wcfg is None else C.byref(wcfg.c), C.byref(cfg),
                                                 C.byref(report), address(rows) if per_episode else None, rows.size,
                                                 c_poll, None),
        progress)
    values = {f: getattr(report, f) for f in _SUMMARY_FIELDS}
    return EvalReport(**values, per_episode=rows if per_episode else None)
