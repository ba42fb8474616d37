"""Immutable Python records (typed namedtuples) of the C info and metrics structs.

Each record lists the fields of its ctypes mirror in _structs, in order (struct_size left out);
_check_fields verifies that at import, so a field added to a mirror cannot be forgotten here.
"""
from __future__ import annotations

import ctypes as C
from typing import TYPE_CHECKING, Any, NamedTuple, Tuple, Type, TypeVar

from . import _structs as S

if TYPE_CHECKING:
    from ._arrays import Float64Array

TERM_NAMES = ("bound", "collision", "capture", "distance", "network")  # DENER_TERM_* order

_R = TypeVar("_R", bound=Tuple[Any, ...])


def to_record(record_type: Type[_R], s: C.Structure) -> _R:
    """The record of a filled struct: its fields by name, C arrays as tuples."""
    values = []
    for f in record_type._fields:  # type: ignore[attr-defined]
        v = getattr(s, f)
        values.append(tuple(v) if isinstance(v, C.Array) else v)
    return record_type(*values)


def _check_fields(record_type: Type[Tuple[Any, ...]], struct: Type[C.Structure]) -> None:
    fields = tuple(f for f, *_ in struct._fields_ if f != "struct_size")
    if record_type._fields != fields:  # type: ignore[attr-defined]
        raise AssertionError("%s's fields %s differ from %s's %s"
                             % (record_type.__name__, record_type._fields, struct.__name__, fields))  # type: ignore


class WorldInfo(NamedTuple):
    """dener_world_info: sizes and counters of a world."""
    n_agents: int
    n_pursuers: int
    n_evaders: int
    n_obstacles: int
    action_dim: int
    obs_stride: int
    obs_dim_pursuer: int
    obs_dim_evader: int
    n_reward_terms: int
    episode_length: int
    steps: int
    episode: int
    rng_state: int  # the reset stream's state (with steps and episode: what a copy restores)


class NetworkStats(NamedTuple):
    """dener_network_stats of the current state."""
    n_edges: int
    mean_degree: float
    reach_share: float
    mean_r_np: float


class StepMetrics(NamedTuple):
    """dener_step_metrics: pursuit statistics of the current state."""
    dist_min: float
    dist_mean: float
    dist_max: float
    captures: int


class EpisodeMetrics(NamedTuple):
    """dener_episode_metrics of one finished training episode; pursuer_terms and evader_terms
    are in TERM_NAMES order."""
    episode: int
    env_steps: int
    update_rounds: int
    pursuer_reward: float
    evader_reward: float
    pursuer_terms: Tuple[float, ...]
    evader_terms: Tuple[float, ...]
    dist_min: float
    dist_mean: float
    dist_max: float
    captures: float
    mean_degree: float
    reach_share: float
    critic_loss: float
    actor_loss: float
    noise_std: float
    elapsed_seconds: float


class DeployStatus(NamedTuple):
    """dener_deploy_status: counters and pursuers per mode (MODE_NAMES order)."""
    ticks: int
    poses_accepted: int
    poses_rejected: int
    estop: int
    n_mode: Tuple[int, ...]
    setpoints_rejected: int
    tracking_failures: int


class RenderLayout(NamedTuple):
    """dener_render_layout: the pixel geometry of a snapshot."""
    width: int
    height: int
    view_half_size: float
    pixels_per_metre: float
    center_col: float
    center_row: float
    scale_bar_metres: float
    scale_bar_pixels: int
    scale_bar_col: int
    scale_bar_row: int


for _record, _struct in ((WorldInfo, S.WorldInfo), (NetworkStats, S.NetworkStats), (StepMetrics, S.StepMetrics),
                         (EpisodeMetrics, S.EpisodeMetrics), (DeployStatus, S.DeployStatus),
                         (RenderLayout, S.RenderLayout)):
    _check_fields(_record, _struct)


class State(NamedTuple):
    """A world's state: agent_pos and agent_vel [n_agents][2], obstacle_pos [n_obstacles][2]."""
    agent_pos: Float64Array
    agent_vel: Float64Array
    obstacle_pos: Float64Array


class Progress(NamedTuple):
    """A trainer's counters: finished episodes, stored transitions, update rounds."""
    episodes: int
    env_steps: int
    update_rounds: int
