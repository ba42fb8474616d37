"""Trainer (MADDPG with a learning evader, dener_trainer) and Policy (exported actors).

Training runs inside one C call. The Python callback is called after every finished episode
with its EpisodeMetrics; returning True stops training once every world's episode of that step
has been reported (the C ABI's rule: all worlds end their episodes together).

Exceptions never unwind through C: an exception raised by the callback is caught, training is
asked to stop, and the exception is raised again after the C call has returned. Ctrl-C is the
same: while train() runs in the main thread, SIGINT only sets a flag (so no KeyboardInterrupt
can fire inside the ctypes callback), the library polls that flag between vector steps and
update rounds (dener_trainer_stop_callback_set), and KeyboardInterrupt is raised once train has
returned: within about a second, however long an episode is. The trainer stops at the episode
end if that is near (under 0.5 s away), else at once, paused mid-episode: train() again
continues the episode exactly, but no checkpoint can be saved until it ends. If train() was
given a `checkpoint` path, the checkpoint is written after the C call returns, whether training
ended, was stopped by the callback, by Ctrl-C or by an exception, so an interrupted run can be
resumed with Trainer.load; after Ctrl-C mid-episode the previous checkpoint file stays as it
was instead.
"""
from __future__ import annotations

import ctypes as C
import weakref
from typing import TYPE_CHECKING, Any, Dict, Optional, Tuple, Union

import numpy as np

from . import _lib
from . import _records as R
from ._arrays import address, as_input, readonly
from ._episodes import call_with_episodes
from .evaluate import evaluate as _evaluate
from ._handle import OwnedHandle
from .config import TrainerConfig, WorldConfig
from .errors import InvalidArgument, StateError
from .world import World

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ._arrays import Float64Array
    from ._episodes import EpisodeCallback, ProgressCallback
    from ._lib import Library, PathArg
    from .deploy import Deployment
    from .evaluate import EvalReport

# A world argument: a WorldConfig, a dict of its fields, a World (its config) or None (defaults).
WorldArg = Union[World, WorldConfig, Dict[str, Any], None]


def _world_config(world: WorldArg) -> WorldConfig:
    if isinstance(world, World):
        return world.config
    return WorldConfig._coerce(world, {})


class Trainer(OwnedHandle):
    """``Trainer(world=None, config=None, **trainer_overrides)``: world is a WorldConfig, a
    dict or a World (its config is used); config a TrainerConfig or a dict; keyword overrides
    apply to the trainer config, e.g. ``Trainer(WorldConfig(n_pursuers=2), batch_size=64)``."""

    _kind, _destroy = "Trainer", "dener_trainer_destroy"

    def __init__(self, world: WorldArg = None, config: Union[TrainerConfig, Dict[str, Any], None] = None,
                 **overrides: Any) -> None:
        wcfg = _world_config(world)
        tcfg = TrainerConfig._coerce(config, overrides)
        lib = _lib.dener_lib()
        h = C.c_void_p()
        lib.dener_trainer_create(C.byref(wcfg.c), C.byref(tcfg.c), C.byref(h))
        self._setup(lib, h.value)

    @classmethod
    def load(cls, path: PathArg) -> Trainer:
        """A trainer from a checkpoint: training continues exactly where it stopped."""
        lib = _lib.dener_lib()
        h = C.c_void_p()
        lib.dener_trainer_load(_lib.path_arg(path), C.byref(h))
        t = cls.__new__(cls)
        t._setup(lib, h.value)
        return t

    def _setup(self, lib: Library, handle: Optional[int]) -> None:
        self._lib, self._h = lib, handle
        wcfg, _ = self.get_config()
        w = World(wcfg)  # only to learn the sizes the trainer's observations have
        self.n_agents, self.obs_stride = w.n_agents, w.obs_stride
        w.close()
        self._actions = np.zeros((self.n_agents, 2))
        self._actions_view = readonly(self._actions)

    # -- training ------------------------------------------------------------------------------
    def train(self, episodes: int, callback: Optional[EpisodeCallback] = None, checkpoint: Optional[PathArg] = None,
              include_replay: bool = True) -> int:
        """Train until at least `episodes` more episodes have finished (counted over all worlds:
        the count can overshoot to the next multiple of n_worlds). callback(metrics) is called
        per finished episode; a true return value stops training. With `checkpoint` (a path),
        a checkpoint is saved when the C call returns, however training ended. Returns the
        number of episodes finished by this call."""
        if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes <= 0:
            raise InvalidArgument("episodes = %r must be an integer > 0" % (episodes,))
        before = self.progress().episodes
        raised, caught = call_with_episodes(
            lambda c_callback: self._lib.dener_trainer_train(self.handle, int(episodes), c_callback, None), callback,
            self.handle)
        if checkpoint is not None:
            try:
                self.save(checkpoint, include_replay=include_replay)
            except StateError:
                # Ctrl-C mid-episode pauses the trainer there (dener_trainer_stop_callback_set),
                # where no checkpoint can be written: the previous checkpoint file stays.
                if not caught:
                    raise
            except BaseException as e:
                # A failed save is reported; what stopped training stays attached to it.
                if raised:
                    raise e from raised
                if caught:
                    raise e from KeyboardInterrupt()
                raise
        if raised:
            raise raised
        if caught:
            raise KeyboardInterrupt
        return self.progress().episodes - before

    def progress(self) -> R.Progress:
        """Progress(episodes, env_steps, update_rounds)."""
        e, s, u = C.c_int64(), C.c_int64(), C.c_int64()
        self._lib.dener_trainer_progress_get(self.handle, C.byref(e), C.byref(s), C.byref(u))
        return R.Progress(e.value, s.value, u.value)

    def act(self, observations: ArrayLike, explore: bool = False) -> Float64Array:
        """Actions [n_agents][2] for one world's observations [n_agents][obs_stride] (as
        World.observations() gives them). explore=False: deterministic actors. Returns a
        read-only view of the trainer's own buffer (overwritten by the next act)."""
        obs = as_input(observations, (self.n_agents, self.obs_stride), "observations")
        self._lib.dener_trainer_act(self.handle, address(obs), obs.size, address(self._actions),
                                    self._actions.size, 1 if explore else 0)
        return self._actions_view

    def get_config(self) -> Tuple[WorldConfig, TrainerConfig]:
        """(WorldConfig, TrainerConfig) the trainer runs with."""
        w, t = WorldConfig(), TrainerConfig()
        self._lib.dener_trainer_config_get(self.handle, C.byref(w.c), C.byref(t.c))
        return w, t

    @property
    def world_config(self) -> WorldConfig:
        """The WorldConfig the trainer runs with (get_config()[0])."""
        return self.get_config()[0]

    @property
    def config(self) -> TrainerConfig:
        """The TrainerConfig the trainer runs with (get_config()[1])."""
        return self.get_config()[1]

    def save(self, path: PathArg, include_replay: bool = True) -> None:
        """Write a checkpoint (atomically: the old file or the new one, never a torn one)."""
        self._lib.dener_trainer_save(self.handle, _lib.path_arg(path), 1 if include_replay else 0)

    def export_policy(self, path: PathArg) -> None:
        """Write the actors and the world config as a policy file (safetensors)."""
        self._lib.dener_trainer_export_policy(self.handle, _lib.path_arg(path))


class Policy(OwnedHandle):
    """Exported actors: ``Policy(path)`` (a policy file or a checkpoint). act(agent, obs) runs
    agent's deterministic actor on its own observation alone."""

    _kind, _destroy = "Policy", "dener_policy_destroy"

    def __init__(self, path: PathArg) -> None:
        self._h = None
        # The Deployments that use this policy's handle.
        self._borrowers: weakref.WeakSet[Deployment] = weakref.WeakSet()
        lib = _lib.dener_lib()
        h = C.c_void_p()
        lib.dener_policy_load(_lib.path_arg(path), C.byref(h))
        self._lib, self._h = lib, h.value
        cfg = self.world_config()
        self.n_agents = cfg.n_pursuers + cfg.n_evaders
        self._action = np.zeros(2)
        self._action_view = readonly(self._action)

    @classmethod
    def load(cls, path: PathArg) -> Policy:
        """The same as Policy(path)."""
        return cls(path)

    def close(self) -> None:
        """Destroy the C policy now (not while a Deployment borrows it). Idempotent."""
        if getattr(self, "_h", None) is not None and any(d._h is not None for d in self._borrowers):
            raise StateError("this Policy is used by an open Deployment: close the Deployment first")
        super().close()

    def world_config(self) -> WorldConfig:
        """The WorldConfig the policy was trained in (its observation layout must be reproduced)."""
        cfg = WorldConfig()
        self._lib.dener_policy_world_config_get(self.handle, C.byref(cfg.c))
        return cfg

    def evaluate(self, episodes: int = 100, seed: int = 12345, world: WorldArg = None, per_episode: bool = False,
                 progress: Optional[ProgressCallback] = None) -> EvalReport:
        """The paper's Table II evaluation by the library (dener_policy_evaluate): `episodes`
        episodes, episode k from seed + k, every agent acting deterministically on its own
        observation, in the world the policy was trained in, or in `world` (a WorldConfig, a dict
        or a World whose observation layout is the policy's). Returns a dener.EvalReport; with
        per_episode=True its per_episode is a structured NumPy array, one row per episode.
        progress(episode, episodes), if given, is called before every episode; a true return
        value stops the evaluation (StateError). Ctrl-C stops it too (KeyboardInterrupt)."""
        return _evaluate(self, episodes=episodes, seed=seed, world=world, per_episode=per_episode, progress=progress)

    def act(self, agent: int, observation: ArrayLike) -> Float64Array:
        """Agent `agent`'s action (2 values) for its observation (at least obs_dim(agent)
        values; a zero-padded row of World.observations() will do). A read-only view of the
        policy's own buffer."""
        obs = np.ascontiguousarray(observation, dtype=np.float64).ravel()
        self._lib.dener_policy_act(self.handle, int(agent), address(obs), obs.size, address(self._action), 2)
        return self._action_view

    def act_all(self, observations: ArrayLike) -> Float64Array:
        """Actions [n_agents][2] (a new array) for observations [n_agents][...], each agent on its
        own row."""
        obs = np.asarray(observations, dtype=np.float64)
        if obs.ndim != 2 or obs.shape[0] != self.n_agents:
            raise InvalidArgument("observations has shape %s, expected (%d, obs_stride)" % (obs.shape, self.n_agents))
        return np.stack([self.act(i, obs[i]).copy() for i in range(self.n_agents)])
