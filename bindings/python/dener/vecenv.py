"""VecEnv: B worlds stepped in parallel threads into buffers this object owns (dener_vecenv).

As for World, the arrays returned are read-only views of the VecEnv's own buffers, which the
C calls write into: zero-copy, and overwritten by the next step or reset.
"""
from __future__ import annotations

import ctypes as C
from typing import TYPE_CHECKING, Any, Dict, NamedTuple, Optional, Tuple, Union

import numpy as np

from . import _lib
from . import _records as R
from . import _structs as S
from ._arrays import address, as_input, readonly
from ._handle import OwnedHandle
from .config import VecEnvConfig, WorldConfig

from .world import World

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ._arrays import BoolArray, Float64Array


class VecStep(NamedTuple):
    """One VecEnv step: obs [B][n_agents][obs_stride] after the step (after an
    auto-reset: the new episode's first), rewards [B][n_agents], terms [B][n_agents][n_reward_terms],
    done [B] (bool: the episode reached episode_length at this step), final_obs (the observation at
    the end of the step, before any auto-reset: what a replay buffer stores as the next one)."""
    obs: Float64Array
    rewards: Float64Array
    terms: Float64Array
    done: BoolArray
    final_obs: Float64Array


class VecEnv(OwnedHandle):
    """B copies of one world. ``VecEnv(config, n_worlds=8, n_threads=2, auto_reset=True,
    **world_overrides)``; n_worlds / n_threads / auto_reset left None take the library's
    defaults (1 world, one thread per core, auto-reset on). Results do not depend on n_threads.
    """

    _kind, _destroy = "VecEnv", "dener_vecenv_destroy"

    def __init__(self, config: Union[WorldConfig, Dict[str, Any], None] = None, *, n_worlds: Optional[int] = None,
                 n_threads: Optional[int] = None, auto_reset: Optional[bool] = None, **world_overrides: Any) -> None:
        wcfg = WorldConfig._coerce(config, world_overrides)
        given: Dict[str, Any] = {k: v for k, v in (("n_worlds", n_worlds), ("n_threads", n_threads),
                                                   ("auto_reset", auto_reset)) if v is not None}
        vcfg = VecEnvConfig(**given)
        lib = _lib.dener_lib()
        h = C.c_void_p()
        lib.dener_vecenv_create(C.byref(wcfg.c), C.byref(vcfg.c), C.byref(h))
        self._lib, self._h = lib, h.value
        self._worlds: Dict[int, World] = {}
        self.world_config, self.vec_config = wcfg, vcfg
        info, self.n_worlds = self.info()
        self.n_agents, self.n_pursuers, self.n_evaders = info.n_agents, info.n_pursuers, info.n_evaders
        self.n_obstacles, self.obs_stride, self.action_dim = info.n_obstacles, info.obs_stride, info.action_dim
        self.n_reward_terms, self.episode_length = info.n_reward_terms, info.episode_length
        b, a, s, t = self.n_worlds, self.n_agents, self.obs_stride, self.n_reward_terms
        self._obs, self._final_obs = np.zeros((b, a, s)), np.zeros((b, a, s))
        self._rewards, self._terms = np.zeros((b, a)), np.zeros((b, a, t))
        self._done = np.zeros(b, dtype=np.uint8)
        # done is uint8 0/1 in C; a bool view of the same bytes reads it without a copy.
        self._step_views = VecStep(readonly(self._obs), readonly(self._rewards), readonly(self._terms),
                                   readonly(self._done.view(np.bool_)), readonly(self._final_obs))
        self._out_args = (address(self._obs), self._obs.size, address(self._rewards), self._rewards.size,
                          address(self._terms), self._terms.size, address(self._done), self._done.size,
                          address(self._final_obs), self._final_obs.size)

    def _release(self, h: int) -> None:
        # Worlds borrowed with world() become unusable with their vecenv.
        for w in self._worlds.values():
            w._h = None
        self._lib.dener_vecenv_destroy(h)

    def info(self) -> Tuple[R.WorldInfo, int]:
        """(WorldInfo of world 0, n_worlds)."""
        s = S.sized(S.WorldInfo)
        n = C.c_int32()
        self._lib.dener_vecenv_info_get(self.handle, C.byref(s), C.byref(n))
        return R.to_record(R.WorldInfo, s), n.value

    def reset(self, seed: Optional[int] = None) -> Float64Array:
        """Reset every world; world b's seed stream restarts from (seed, b). seed None means the
        world config's seed. Returns the first observations, [B][n_agents][obs_stride]."""
        if seed is None:
            seed = self.world_config.seed
        self._lib.dener_vecenv_reset(self.handle, int(seed), address(self._obs), self._obs.size)
        return self._step_views.obs

    def step(self, actions: ArrayLike) -> VecStep:
        """Step every world with actions [B][n_agents][2]; returns a VecStep of views."""
        a = as_input(actions, (self.n_worlds, self.n_agents, 2), "actions")
        self._lib.dener_vecenv_step(self.handle, address(a), a.size, *self._out_args)
        return self._step_views

    @property
    def observations(self) -> Float64Array:
        """The observations of the last reset or step (no C call)."""
        return self._step_views.obs

    def world(self, b: int) -> World:
        """World b as a World (borrowed: valid while this VecEnv is open; do not use it while
        step runs). Read its state, network, metrics; set_state works on it too."""
        b = int(b)
        w = self._worlds.get(b)
        if w is None:
            h = C.c_void_p()
            self._lib.dener_vecenv_world_get(self.handle, b, C.byref(h))
            w = self._worlds[b] = World._borrow(self._lib, h.value, self)
        return w

    def __repr__(self) -> str:
        return "<dener.VecEnv %d worlds of %d agents>" % (self.n_worlds, self.n_agents)
