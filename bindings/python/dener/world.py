"""World: one simulated arena (dener_world).

Outputs are zero-copy: the World owns one NumPy buffer per output, allocated once, and every
call hands that buffer to the C function, which writes into it. The arrays returned are
read-only views of those buffers, so they show the latest call's values: a later call
overwrites them. Keep a result across calls with .copy().
"""
from __future__ import annotations

import ctypes as C
from typing import TYPE_CHECKING, Any, Dict, Optional, Tuple, Union

import numpy as np

from . import _lib
from . import _records as R
from . import _structs as S
from ._arrays import address, as_input, readonly
from ._handle import OwnedHandle
from .config import WorldConfig

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ._arrays import Float64Array, Int32Array
    from ._lib import Library


class World(OwnedHandle):
    """A world made from a WorldConfig (or a dict) and keyword overrides, e.g.
    ``World(n_pursuers=10, protocol="knn")``. Created reset (episode 0 from the config's seed).
    """

    _kind, _destroy = "World", "dener_world_destroy"

    def __init__(self, config: Union[WorldConfig, Dict[str, Any], None] = None, **overrides: Any) -> None:
        cfg = WorldConfig._coerce(config, overrides)
        lib = _lib.dener_lib()
        h = C.c_void_p()
        lib.dener_world_create(C.byref(cfg.c), C.byref(h))
        self._setup(lib, h.value, owner=None)

    @classmethod
    def _borrow(cls, lib: Library, handle: Optional[int], owner: Any) -> World:
        """A World over a handle owned by someone else (a VecEnv): never destroyed here."""
        w = cls.__new__(cls)
        w._setup(lib, handle, owner)
        return w

    def _setup(self, lib: Library, handle: Optional[int], owner: Any) -> None:
        self._lib = lib
        self._owner = owner
        self._h = handle
        info = self.info()
        self.n_agents, self.n_pursuers = info.n_agents, info.n_pursuers
        self.n_evaders, self.n_obstacles = info.n_evaders, info.n_obstacles
        self.obs_stride, self.action_dim = info.obs_stride, info.action_dim
        self.n_reward_terms, self.episode_length = info.n_reward_terms, info.episode_length
        a, s, t, m = self.n_agents, self.obs_stride, self.n_reward_terms, self.n_obstacles
        dims = np.empty(a, dtype=np.int32)
        d = C.c_int32()
        for i in range(a):
            lib.dener_world_obs_dim_get(handle, i, C.byref(d))
            dims[i] = d.value
        self._obs_dims = readonly(dims)
        self._obs = np.zeros((a, s))
        self._rewards = np.zeros(a)
        self._terms = np.zeros((a, t))
        self._pos, self._vel, self._obst = np.zeros((a, 2)), np.zeros((a, 2)), np.zeros((m, 2))
        self._offsets = np.zeros(a + 1, dtype=np.int32)
        self._indices = np.zeros(max(4 * a, 16), dtype=np.int32)  # grown when a network needs more
        self._views = {k: readonly(getattr(self, k)) for k in ("_obs", "_rewards", "_terms", "_pos", "_vel", "_obst",
                                                              "_offsets")}

    # -- lifetime ------------------------------------------------------------------------------
    def _closed_message(self) -> str:
        return "this World is closed" if self._owner is None else "this World belongs to a VecEnv that is closed"

    def _release(self, h: int) -> None:
        if self._owner is None:  # a world borrowed from a VecEnv is only forgotten
            self._lib.dener_world_destroy(h)

    # -- queries -------------------------------------------------------------------------------
    def info(self) -> R.WorldInfo:
        """dener_world_info (sizes, and steps / episode counters now)."""
        s = S.sized(S.WorldInfo)
        self._lib.dener_world_info_get(self.handle, C.byref(s))
        return R.to_record(R.WorldInfo, s)

    @property
    def config(self) -> WorldConfig:
        """A copy of the world's config."""
        cfg = WorldConfig()
        self._lib.dener_world_config_get(self.handle, C.byref(cfg.c))
        return cfg

    @property
    def obs_dims(self) -> Int32Array:
        """Every agent's observation size, [n_agents] (rows of observations() are obs_stride
        long and zero-padded beyond it)."""
        return self._obs_dims

    # -- episode -------------------------------------------------------------------------------
    def reset(self, seed: Optional[int] = None) -> Float64Array:
        """Start the next episode from the world's seed stream, or, with `seed`, restart the
        stream at `seed` (the same seed always gives the same episode). Returns observations()."""
        if seed is None:
            self._lib.dener_world_reset(self.handle)
        else:
            self._lib.dener_world_reset_seeded(self.handle, int(seed))
        return self.observations()

    def step(self, actions: ArrayLike) -> Tuple[Float64Array, Float64Array]:
        """Advance one step with u for every agent, [n_agents][2]. Returns (observations(),
        rewards()) after the step."""
        a = as_input(actions, (self.n_agents, 2), "actions")
        self._lib.dener_world_step(self.handle, address(a), a.size)
        return self.observations(), self.rewards()

    def observations(self) -> Float64Array:
        """Every agent's observation, [n_agents][obs_stride], into the World's own buffer."""
        self._lib.dener_world_observe(self.handle, address(self._obs), self._obs.size)
        return self._views["_obs"]

    def observation(self, agent: int) -> Float64Array:
        """Agent `agent`'s observation row of the last observations() / step / reset, cut to its
        obs_dims[agent] values (a view, no C call)."""
        return self._views["_obs"][agent, :self._obs_dims[agent]]

    def rewards(self) -> Float64Array:
        """The last step's reward per agent, [n_agents] (zeros after a reset or set_state)."""
        self._lib.dener_world_rewards_get(self.handle, address(self._rewards), self._rewards.size)
        return self._views["_rewards"]

    def reward_terms(self) -> Float64Array:
        """The last step's reward terms, [n_agents][n_reward_terms] in TERM_NAMES order; each row
        sums to the agent's reward."""
        self._lib.dener_world_reward_terms_get(self.handle, address(self._terms), self._terms.size)
        return self._views["_terms"]

    # -- state ---------------------------------------------------------------------------------
    def get_state(self) -> R.State:
        """State(agent_pos [n_agents][2], agent_vel [n_agents][2], obstacle_pos [n_obstacles][2])."""
        self._lib.dener_world_state_get(self.handle, address(self._pos), self._pos.size, address(self._vel),
                                        self._vel.size, address(self._obst), self._obst.size)
        return R.State(self._views["_pos"], self._views["_vel"], self._views["_obst"])

    def set_state(self, agent_pos: Optional[ArrayLike] = None, agent_vel: Optional[ArrayLike] = None,
                  obstacle_pos: Optional[ArrayLike] = None) -> None:
        """Inject a state; a part left None is kept. Values must be finite (else InvalidArgument
        and nothing changes). The step counter is kept; rewards become zero."""
        args: list[Any] = []
        for value, shape, name in ((agent_pos, (self.n_agents, 2), "agent_pos"),
                                   (agent_vel, (self.n_agents, 2), "agent_vel"),
                                   (obstacle_pos, (self.n_obstacles, 2), "obstacle_pos")):
            if value is None:
                args += [None, 0]
            else:
                a = as_input(value, shape, name)
                args += [a, a.size]
        self._lib.dener_world_state_set(self.handle, *[address(x) if isinstance(x, np.ndarray) else x for x in args])

    # -- network -------------------------------------------------------------------------------
    def neighbours(self) -> Tuple[Int32Array, Int32Array]:
        """The network N_i of every agent in CSR form, (offsets [n_agents + 1], indices): the
        neighbours of agent i are indices[offsets[i]:offsets[i + 1]] (int32)."""
        n = C.c_size_t()
        self._lib.dener_world_neighbours_get(self.handle, None, 0, None, 0, C.byref(n))
        if n.value > self._indices.size:
            self._indices = np.zeros(max(n.value, 2 * self._indices.size), dtype=np.int32)
        self._lib.dener_world_neighbours_get(self.handle, address(self._offsets), self._offsets.size,
                                         address(self._indices), self._indices.size, C.byref(n))
        return self._views["_offsets"], readonly(self._indices[:n.value])

    def network_stats(self) -> R.NetworkStats:
        """NetworkStats(n_edges, mean_degree, reach_share, mean_r_np) of the current state."""
        s = S.sized(S.NetworkStats)
        self._lib.dener_world_network_stats_get(self.handle, C.byref(s))
        return R.to_record(R.NetworkStats, s)

    def metrics(self) -> R.StepMetrics:
        """StepMetrics(dist_min, dist_mean, dist_max, captures) of the current state."""
        s = S.sized(S.StepMetrics)
        self._lib.dener_world_metrics_get(self.handle, C.byref(s))
        return R.to_record(R.StepMetrics, s)

    # -- copies --------------------------------------------------------------------------------
    def __reduce__(self) -> Any:
        """Pickling (and copy.deepcopy): a new World from the config, the state and the counters
        (steps, episode, seed stream), so the copy continues exactly as this one would."""
        info = self.info()
        s = self.get_state()
        return (_restore_world, (self.config.as_dict(), s.agent_pos.copy(), s.agent_vel.copy(),
                                 s.obstacle_pos.copy(), info.steps, info.episode, info.rng_state))

    def __repr__(self) -> str:
        if self._h is None:
            return "<dener.World closed>"
        return "<dener.World %d pursuers, %d evaders, %d obstacles>" % (self.n_pursuers, self.n_evaders,
                                                                         self.n_obstacles)


def _restore_world(config: Dict[str, Any], agent_pos: np.ndarray, agent_vel: np.ndarray, obstacle_pos: np.ndarray,
                   steps: int, episode: int, rng_state: int) -> "World":
    """The World that World.__reduce__ describes."""
    w = World(config)
    w.set_state(agent_pos, agent_vel, obstacle_pos)
    w._lib.dener_world_counters_set(w.handle, steps, episode, rng_state)
    return w
