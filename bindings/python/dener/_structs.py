"""ctypes mirrors of every struct in dener.h and render.h, field for field and in order.

The config structs of libdener (WorldConfig, VecEnvConfig, TrainerConfig, DeployConfig, RunConfig)
and libdener_render's RenderOptions are not written here: the libraries describe them
(dener_config_field_info_get, dener_render_options_field_info_get), and config_struct() builds
each from that description the first time it is used, so a field added to a header needs no
change to this package. The others are written out below.

struct_size is always set from ctypes.sizeof, and the library rejects a size it does not
know, so a mirror that is too short or too long fails loudly; tests/python/test_layout.py
compares every field's offset with a C program compiled against the headers.
"""
from __future__ import annotations

import ctypes as C
from typing import TYPE_CHECKING, Any, Callable, Dict, List, Tuple, Type, TypeVar

if TYPE_CHECKING:
    from ._lib import Library

_S = TypeVar("_S", bound=C.Structure)

TERM_COUNT = 5  # DENER_TERM_COUNT


class FieldInfo(C.Structure):
    """dener_config_field_info: one field of a struct the libraries describe."""
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("name", C.c_char_p),
        ("doc", C.c_char_p),
        ("value_type", C.c_int32),
        ("count", C.c_int32),
        ("offset", C.c_uint32),
        ("size", C.c_uint32),
        ("range", C.c_int32),
        ("min", C.c_double),
        ("max", C.c_double),
        ("default_value", C.POINTER(C.c_double)),
        ("n_names", C.c_int32),
        ("names", C.POINTER(C.c_char_p)),
    ]


# dener_config_kind, and the name this package gives each config struct.
CONFIG_KINDS: Dict[str, int] = {"WorldConfig": 0, "VecEnvConfig": 1, "TrainerConfig": 2, "DeployConfig": 3,
                                "RunConfig": 4}
# The structs of libdener_render that it describes itself: name -> its reflection's functions
# (field count, field info) and its *_default, which checks the built struct's size.
RENDER_REFLECTED: Dict[str, Tuple[str, str, str]] = {
    "RenderOptions": ("dener_render_options_field_count", "dener_render_options_field_info_get",
                      "dener_render_options_default"),
}
# dener_field_type -> the ctypes type of one element.
FIELD_CTYPES: Dict[int, Any] = {0: C.c_int32, 1: C.c_int64, 2: C.c_uint64, 3: C.c_double, 4: C.c_int32, 5: C.c_int32,
                6: C.c_uint8, 7: C.c_uint32, 8: C.c_char_p, 9: C.POINTER(C.c_char_p)}
FIELD_BOOL, FIELD_ENUM, FIELD_STRING = 4, 5, 8


def _reflection(name: str) -> Tuple[Library, Callable[[Any], Any], Callable[[int, Any], Any]]:
    """(the library, count(byref n), info(i, byref info)) of a struct the libraries describe."""
    from . import _lib  # the libraries are loaded on first use, not at import
    if name in CONFIG_KINDS:
        lib, kind = _lib.dener_lib(), CONFIG_KINDS[name]
        return (lib, lambda n: lib.dener_config_field_count(kind, n),
                lambda i, f: lib.dener_config_field_info_get(kind, i, f))
    count, info, _ = RENDER_REFLECTED[name]
    lib = _lib.render_lib()
    return lib, getattr(lib, count), getattr(lib, info)


def field_infos(name: str) -> List[Dict[str, Any]]:
    """The library's description of struct `name` ("WorldConfig", ..., "RenderOptions"): one dict
    per field, in the struct's order: name, doc, type, count, offset, size, range, min, max,
    default (a number, or a tuple for arrays; strings: None), names (enums: the name of each
    value)."""
    _, count, info = _reflection(name)
    n = C.c_int32()
    count(C.byref(n))
    out = []
    for i in range(n.value):
        f = FieldInfo()
        f.struct_size = C.sizeof(f)
        info(i, C.byref(f))
        default = tuple(f.default_value[k] for k in range(f.count))
        out.append({
            "name": f.name.decode(), "doc": f.doc.decode(), "type": f.value_type, "count": f.count,
            "offset": f.offset, "size": f.size, "range": f.range, "min": f.min, "max": f.max,
            "default": None if f.value_type == FIELD_STRING else default[0] if f.count == 1 else default,
            "names": tuple(f.names[k].decode() for k in range(f.n_names)),
        })
    return out


_config_structs: Dict[str, Type[C.Structure]] = {}


def _check_size(name: str, cls: Type[C.Structure]) -> None:
    """The built struct has the library's size: dener_config_kind_get's, or one the struct's
    *_default accepts."""
    from .errors import LibraryError, StructSizeError
    lib = _reflection(name)[0]
    if name in CONFIG_KINDS:
        size = C.c_size_t()
        lib.dener_config_kind_get(CONFIG_KINDS[name], None, C.byref(size))
        if C.sizeof(cls) != size.value:
            raise LibraryError("%s: ctypes size %d, the library's %d" % (name, C.sizeof(cls), size.value))
        return
    try:
        getattr(lib, RENDER_REFLECTED[name][2])(C.byref(cls()), C.sizeof(cls))
    except StructSizeError as e:
        raise LibraryError("%s: the library refuses the ctypes size %d: %s" % (name, C.sizeof(cls), e)) from None


def config_struct(name: str) -> Type[C.Structure]:
    """The ctypes struct of a struct the libraries describe ("WorldConfig", ..., "RenderOptions"),
    built from the library's own description and checked against it (every offset and the
    size)."""
    if name in _config_structs:
        return _config_structs[name]
    from .errors import LibraryError
    infos = field_infos(name)
    fields = [("struct_size", C.c_uint32)]
    for f in infos:
        t = FIELD_CTYPES[f["type"]]
        fields.append((f["name"], t * f["count"] if f["count"] > 1 else t))
    cls = type(name, (C.Structure,), {"_fields_": fields})
    for f in infos:
        if getattr(cls, f["name"]).offset != f["offset"]:
            raise LibraryError("%s.%s: ctypes puts it at offset %d, the library at %d"
                               % (name, f["name"], getattr(cls, f["name"]).offset, f["offset"]))
    _check_size(name, cls)
    _config_structs[name] = cls
    return cls


def __getattr__(name: str) -> Any:  # S.WorldConfig, S.RenderOptions etc., built on first use
    if name in CONFIG_KINDS or name in RENDER_REFLECTED:
        return config_struct(name)
    raise AttributeError("module %r has no attribute %r" % (__name__, name))


class WorldInfo(C.Structure):
    """ctypes mirror of dener_world_info."""
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("n_agents", C.c_int32),
        ("n_pursuers", C.c_int32),
        ("n_evaders", C.c_int32),
        ("n_obstacles", C.c_int32),
        ("action_dim", C.c_int32),
        ("obs_stride", C.c_int32),
        ("obs_dim_pursuer", C.c_int32),
        ("obs_dim_evader", C.c_int32),
        ("n_reward_terms", C.c_int32),
        ("episode_length", C.c_int32),
        ("steps", C.c_int64),
        ("episode", C.c_int64),
        ("rng_state", C.c_uint64),
    ]


class NetworkStats(C.Structure):
    """ctypes mirror of dener_network_stats."""
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("n_edges", C.c_int64),
        ("mean_degree", C.c_double),
        ("reach_share", C.c_double),
        ("mean_r_np", C.c_double),
    ]


class StepMetrics(C.Structure):
    """ctypes mirror of dener_step_metrics."""
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("dist_min", C.c_double),
        ("dist_mean", C.c_double),
        ("dist_max", C.c_double),
        ("captures", C.c_int64),
    ]


class EpisodeMetrics(C.Structure):
    """ctypes mirror of dener_episode_metrics."""
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("episode", C.c_int64),
        ("env_steps", C.c_int64),
        ("update_rounds", C.c_int64),
        ("pursuer_reward", C.c_double),
        ("evader_reward", C.c_double),
        ("pursuer_terms", C.c_double * TERM_COUNT),
        ("evader_terms", C.c_double * TERM_COUNT),
        ("dist_min", C.c_double),
        ("dist_mean", C.c_double),
        ("dist_max", C.c_double),
        ("captures", C.c_double),
        ("mean_degree", C.c_double),
        ("reach_share", C.c_double),
        ("critic_loss", C.c_double),
        ("actor_loss", C.c_double),
        ("noise_std", C.c_double),
        ("elapsed_seconds", C.c_double),
    ]


DEPLOY_MODE_COUNT = 7  # DENER_DEPLOY_MODE_COUNT


class DeployPose(C.Structure):
    """ctypes mirror of dener_deploy_pose (no struct_size: a plain value type)."""
    _fields_ = [
        ("t", C.c_double),
        ("x", C.c_double),
        ("y", C.c_double),
        ("z", C.c_double),
        ("yaw", C.c_double),
    ]


class DeploySetpoint(C.Structure):
    """ctypes mirror of dener_deploy_setpoint (no struct_size: a plain value type)."""
    _fields_ = [
        ("drone", C.c_int32),
        ("mode", C.c_int32),
        ("x", C.c_double),
        ("y", C.c_double),
        ("z", C.c_double),
        ("yaw", C.c_double),
        ("vx", C.c_double),
        ("vy", C.c_double),
    ]


class DeployStatus(C.Structure):
    """ctypes mirror of dener_deploy_status."""
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("ticks", C.c_int64),
        ("poses_accepted", C.c_int64),
        ("poses_rejected", C.c_int64),
        ("estop", C.c_int32),
        ("n_mode", C.c_int32 * DEPLOY_MODE_COUNT),
        ("setpoints_rejected", C.c_int64),
        ("tracking_failures", C.c_int64),
    ]


class RenderLayout(C.Structure):
    """ctypes mirror of dener_render_layout."""
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("width", C.c_int32),
        ("height", C.c_int32),
        ("view_half_size", C.c_double),
        ("pixels_per_metre", C.c_double),
        ("center_col", C.c_double),
        ("center_row", C.c_double),
        ("scale_bar_metres", C.c_double),
        ("scale_bar_pixels", C.c_int32),
        ("scale_bar_col", C.c_int32),
        ("scale_bar_row", C.c_int32),
    ]


# The C name of each written-out mirror, for messages and the layout test (c_names() adds the
# config structs built from the library's reflection).
C_NAMES: Dict[Type[C.Structure], str] = {
    FieldInfo: "dener_config_field_info",
    WorldInfo: "dener_world_info",
    NetworkStats: "dener_network_stats",
    StepMetrics: "dener_step_metrics",
    EpisodeMetrics: "dener_episode_metrics",
    DeployPose: "dener_deploy_pose",
    DeploySetpoint: "dener_deploy_setpoint",
    DeployStatus: "dener_deploy_status",
    RenderLayout: "dener_render_layout",
}


CONFIG_C_NAMES: Dict[str, str] = {"WorldConfig": "dener_world_config", "VecEnvConfig": "dener_vecenv_config",
                                  "TrainerConfig": "dener_trainer_config", "DeployConfig": "dener_deploy_config",
                                  "RunConfig": "dener_run_config"}
RENDER_C_NAMES: Dict[str, str] = {"RenderOptions": "dener_render_options"}


def c_names() -> Dict[Type[C.Structure], str]:
    """Every mirror with its C name: the written-out ones and the structs built from the
    libraries' reflection (loads both libraries)."""
    built = {config_struct(k): v for k, v in {**CONFIG_C_NAMES, **RENDER_C_NAMES}.items()}
    return {**built, **C_NAMES}


def sized(struct_type: Type[_S]) -> _S:
    """A zeroed struct with struct_size set (for output structs the caller sizes)."""
    s = struct_type()
    s.struct_size = C.sizeof(struct_type)
    return s


# -- Evaluation (dener_policy_evaluate) ---------------------------------------------------------

class EvalConfig(C.Structure):
    """ctypes mirror of dener_eval_config."""
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("episodes", C.c_int64),
        ("seed", C.c_uint64),
    ]


class EvalEpisode(C.Structure):
    """ctypes mirror of dener_eval_episode."""
    _fields_ = [
        ("dist_min", C.c_double),
        ("dist_mean", C.c_double),
        ("dist_max", C.c_double),
        ("captures", C.c_double),
        ("mean_degree", C.c_double),
        ("reach_share", C.c_double),
    ]


class EvalReport(C.Structure):
    """ctypes mirror of dener_eval_report."""
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("episodes", C.c_int64),
        ("seed", C.c_uint64),
        ("steps_per_episode", C.c_int64),
        ("dist_min_mean", C.c_double),
        ("dist_min_std", C.c_double),
        ("dist_mean_mean", C.c_double),
        ("dist_mean_std", C.c_double),
        ("dist_max_mean", C.c_double),
        ("dist_max_std", C.c_double),
        ("capture_rate", C.c_double),
        ("captures_mean", C.c_double),
        ("captures_std", C.c_double),
        ("mean_degree_mean", C.c_double),
        ("mean_degree_std", C.c_double),
        ("reach_share_mean", C.c_double),
        ("reach_share_std", C.c_double),
        ("seconds", C.c_double),
    ]


C_NAMES.update({
    EvalConfig: "dener_eval_config",
    EvalEpisode: "dener_eval_episode",
    EvalReport: "dener_eval_report",
})


# -- Runs (dener_run_*) ---------------------------------------------------------------------------

class RunInfo(C.Structure):
    """ctypes mirror of dener_run_info."""
    _fields_ = [
        ("struct_size", C.c_uint32),
        ("dir", C.c_char_p),
        ("episodes", C.c_int64),
        ("start_episode", C.c_int64),
        ("metrics_rows", C.c_int64),
        ("checkpoint_episode", C.c_int64),
        ("checkpoint_replay", C.c_int32),
        ("stopped", C.c_int32),
        ("elapsed_seconds", C.c_double),
        ("checkpoint_seconds", C.c_double),
        # Where this handle's training time went (dener.h: time_*_seconds).
        ("time_act_seconds", C.c_double),
        ("time_env_seconds", C.c_double),
        ("time_store_seconds", C.c_double),
        ("time_update_seconds", C.c_double),
        ("time_episode_seconds", C.c_double),
        ("time_checkpoint_seconds", C.c_double),
        ("time_logging_seconds", C.c_double),
    ]


C_NAMES.update({RunInfo: "dener_run_info"})
