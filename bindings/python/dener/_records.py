"""Immutable Python records (namedtuples) of the C info and metrics structs."""
import collections
import ctypes as C

from . import _structs as S

TERM_NAMES = ("bound", "collision", "capture", "distance", "network")  # DENER_TERM_* order


def _record_type(struct, name, doc):
    fields = [f for f, _ in struct._fields_ if f != "struct_size"]
    t = collections.namedtuple(name, fields)
    t.__doc__ = doc
    return t


def to_record(record_type, s):
    values = []
    for f in record_type._fields:
        v = getattr(s, f)
        values.append(tuple(v) if isinstance(v, C.Array) else v)
    return record_type(*values)


WorldInfo = _record_type(S.WorldInfo, "WorldInfo", "dener_world_info: sizes and counters of a world.")
NetworkStats = _record_type(S.NetworkStats, "NetworkStats", "dener_network_stats of the current state.")
StepMetrics = _record_type(S.StepMetrics, "StepMetrics", "dener_step_metrics: pursuit statistics of the current state.")
EpisodeMetrics = _record_type(
    S.EpisodeMetrics, "EpisodeMetrics",
    "dener_episode_metrics of one finished training episode; pursuer_terms and evader_terms "
    "are in TERM_NAMES order.")
DeployStatus = _record_type(S.DeployStatus, "DeployStatus",
                            "dener_deploy_status: counters and pursuers per mode (MODE_NAMES order).")
RenderLayout = _record_type(S.RenderLayout, "RenderLayout", "dener_render_layout: the pixel geometry of a snapshot.")
State = collections.namedtuple("State", ["agent_pos", "agent_vel", "obstacle_pos"])
State.__doc__ = "A world's state: agent_pos and agent_vel [n_agents][2], obstacle_pos [n_obstacles][2]."
Progress = collections.namedtuple("Progress", ["episodes", "env_steps", "update_rounds"])
Progress.__doc__ = "A trainer's counters: finished episodes, stored transitions, update rounds."
