"""dener: drone swarms pursuing a learning evader (MPE world, DeNeR networking reward,
MADDPG), through libdener's C ABI with ctypes and NumPy.

    import dener
    world = dener.World(n_pursuers=10, protocol="knn")
    obs = world.reset(seed=1)
    obs, rewards = world.step(np.zeros((world.n_agents, 2)))

The library is found through $DENER_LIBRARY, $DENER_LIB_DIR, the install prefix, the system
loader or /usr/local/lib (see dener._lib), on first use; one of another ABI major is refused.

Thread safety is the C ABI's: distinct objects may be used from distinct threads at once, one
object by one thread at a time. Long C calls (VecEnv.step, Trainer.train) release the GIL.
"""
from __future__ import annotations

from . import errors
from ._lib import ABI_VERSION, RENDER_ABI_VERSION
from ._records import (TERM_NAMES, DeployStatus, EpisodeMetrics, NetworkStats, Progress, RenderLayout, State,
                       StepMetrics, WorldInfo)
from .config import RenderOptions, RunConfig, TrainerConfig, VecEnvConfig, WorldConfig
from .errors import (AbiVersionError, BufferTooSmall, Error, FormatError, InternalError, InvalidArgument,
                     IoError, LibraryError, NullPointer, OutOfMemory, RenderUnavailable, StateError,
                     StructSizeError)
from .deploy import MODE_NAMES, SETPOINT_DTYPE, DeployConfig, Deployment
from .evaluate import EPISODE_DTYPE, EvalReport
from . import spaces, simple_tag_v3
from .parallel_env import ParallelEnv
from .spaces import Box, Discrete
from .vec_parallel_env import VecParallelEnv
from .render import Recorder, render_layout, render_snapshot, render_snapshot_png
from .run import Run, RunInfo, report_json
from .trainer import Policy, Trainer
from .vecenv import VecEnv, VecStep
from .world import World

__version__ = "0.2.0"  # the DENER_VERSION this package was written with


def version() -> str:
    """The loaded libdener's version string, e.g. "0.2.0"."""
    from ._lib import dener_lib
    return dener_lib().dener_version().decode()


def abi_version() -> int:
    """The loaded libdener's ABI major (always ABI_VERSION: another one is refused)."""
    from ._lib import dener_lib
    return dener_lib().dener_abi_version()


def library_path() -> str:
    """The path (or SONAME) libdener was loaded from."""
    from ._lib import dener_lib
    return dener_lib().path


__all__ = [
    "ABI_VERSION", "RENDER_ABI_VERSION", "TERM_NAMES", "World", "VecEnv", "VecStep", "ParallelEnv", "VecParallelEnv", "Box", "Discrete", "spaces", "simple_tag_v3",
    "Trainer", "Policy", "WorldConfig", "VecEnvConfig", "TrainerConfig", "RenderOptions", "WorldInfo",
    "NetworkStats", "StepMetrics", "EpisodeMetrics", "RenderLayout", "State", "Progress", "render_snapshot",
    "render_snapshot_png", "render_layout", "Recorder", "Error", "InvalidArgument", "NullPointer",
    "BufferTooSmall", "StructSizeError", "OutOfMemory", "IoError", "FormatError", "StateError", "InternalError",
    "Deployment", "DeployConfig", "DeployStatus", "MODE_NAMES", "SETPOINT_DTYPE", "EvalReport", "EPISODE_DTYPE",
    "LibraryError", "AbiVersionError", "RenderUnavailable", "errors", "version", "abi_version", "library_path",
    "Run", "RunConfig", "RunInfo", "report_json",
]
