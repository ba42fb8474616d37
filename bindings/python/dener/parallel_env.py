"""ParallelEnv: a World behind PettingZoo's parallel API. It *is* a pettingzoo.ParallelEnv with
gymnasium.spaces when those packages are importable, and works without them (with the
stand-ins of dener.spaces), so it drops into existing MARL code:

    env = dener.ParallelEnv(n_pursuers=3, protocol="knn")
    observations, infos = env.reset(seed=42)
    while env.agents:
        actions = {agent: env.action_space(agent).sample() for agent in env.agents}
        observations, rewards, terminations, truncations, infos = env.step(actions)
    env.close()

Agents are "pursuer_0" .. "pursuer_{P-1}", then "evader_0" .. (agent_names renames them). An
episode ends by truncation after episode_length steps (max_cycles); no agent terminates earlier.

Actions (`actions=`):
  "force"    Box(-1, 1, (2,)): u itself, clipped to the box (the physics would not clip it).
  "discrete" Discrete(5), MPE2's mapping: 0 none, 1 u_x = -1, 2 u_x = +1, 3 u_y = -1, 4 u_y = +1.
  "mpe2_box" Box(0, 1, (5,)), MPE2's continuous mapping: u = (a[2] - a[1], a[4] - a[3]).
``continuous_actions=False`` (MPE2's name) means "discrete".

MPE2 names are accepted as aliases: max_cycles (episode_length), num_adversaries (n_pursuers),
num_good (n_evaders), num_obstacles (n_obstacles). ``dtype=np.float32`` makes every space,
observation and state float32 (MPE2's); the default float64 gives the world's numbers exactly.
For MPE2's dynamics and reward use dener.simple_tag_v3, or pass reward_mode="mpe",
protocol="none", integration="mpe2" (see the README: the two integration orders).

infos[agent] is {} unless reward_terms=True, when it holds {"reward_terms": {name: value}} with
the step's Table I terms (they sum to the reward). Observations are new arrays every step
(copy_observations=False gives read-only views of one buffer, overwritten by the next step).
The env pickles and deep-copies: the copy is rebuilt from the config and the full state, seed
stream and spaces' generators included, so it continues exactly as the original would.
"""
from __future__ import annotations

import warnings
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import spaces
from ._arrays import address, readonly
from ._records import TERM_NAMES
from .errors import InvalidArgument, StateError
from .world import World

try:  # a dener env *is* a PettingZoo ParallelEnv (isinstance checks of wrappers pass)
    from pettingzoo import ParallelEnv as _ParallelEnvBase
except ImportError:  # the binding works without PettingZoo
    _ParallelEnvBase = object

# Each format's action shape per agent, and what its values must be (for error messages).
ACTION_SHAPES = {"force": (2,), "discrete": (), "mpe2_box": (5,)}
ACTION_RULES = {"force": "expected shape (2,)", "discrete": "expected an integer in 0 .. 4",
                "mpe2_box": "expected shape (5,)"}
ACTION_FORMATS = tuple(ACTION_SHAPES)
# The clip ufunc itself: np.clip's Python wrapper costs 10x the clipping of 2n values.
_clip = (np._core if hasattr(np, "_core") else np.core).umath.clip
# MPE2's Discrete(5) actions as u (simple_env.py _set_action): none, -x, +x, -y, +y.
DISCRETE_U = np.array([[0.0, 0.0], [-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]])
# MPE2 keyword -> dener world field.
MPE2_ALIASES = {"max_cycles": "episode_length", "num_adversaries": "n_pursuers", "num_good": "n_evaders",
                "num_obstacles": "n_obstacles"}


def actions_to_u(fmt: str, a: Optional[np.ndarray], out: np.ndarray) -> bool:
    """Actions `a` of format `fmt`, one per row of `out` ([..., 2]), written into `out` as u:
    "force" clipped to [-1, 1], "discrete" through DISCRETE_U, "mpe2_box" as (a2 - a1, a4 - a3).
    False (out partly written) if `a` is None, not of shape out.shape[:-1] + ACTION_SHAPES[fmt],
    or a discrete one is not an integer in 0 .. 4. ParallelEnv and VecParallelEnv both use it."""
    if a is None or a.shape != out.shape[:-1] + ACTION_SHAPES[fmt]:
        return False
    if fmt == "force":
        _clip(a, -1.0, 1.0, out=out)
    elif fmt == "discrete":
        # np.take checks the top of the range but wraps negative indices around.
        if a.dtype.kind not in "iu" or (a.size and a.min() < 0):
            return False
        try:
            np.take(DISCRETE_U, a, axis=0, out=out)
        except IndexError:
            return False
    else:
        np.subtract(a[..., 2::2], a[..., 1::2], out=out)
    return True


class ParallelEnv(_ParallelEnvBase):
    """PettingZoo parallel environment over one World (see the module docstring).

    ``ParallelEnv(config=None, *, render_mode=None, render_options=None, actions="force",
    continuous_actions=None, dtype=np.float64, agent_names=("pursuer", "evader"),
    reward_terms=False, copy_observations=True, **world_fields)``, where world_fields are
    WorldConfig fields or their MPE2 aliases.
    """

    metadata: Dict[str, Any] = {"name": "dener_pursuit_v0", "render_modes": ["human", "rgb_array"],
                                "is_parallelizable": True, "render_fps": 10}

    def __init__(self, config: Any = None, *, render_mode: Optional[str] = None,
                 render_options: Optional[Dict[str, Any]] = None, actions: str = "force",
                 continuous_actions: Optional[bool] = None, dtype: Any = np.float64,
                 agent_names: Sequence[str] = ("pursuer", "evader"), reward_terms: bool = False,
                 copy_observations: bool = True, **world_fields: Any):
        if render_mode not in (None, "human", "rgb_array"):
            raise InvalidArgument("render_mode = %r is not one of None, 'human', 'rgb_array'" % (render_mode,))
        if continuous_actions is not None:
            actions = "force" if continuous_actions else "discrete"
        if actions not in ACTION_FORMATS:
            raise InvalidArgument("actions = %r is not one of %s" % (actions, ", ".join(ACTION_FORMATS)))
        dtype = np.dtype(dtype)
        if dtype not in (np.float32, np.float64):
            raise InvalidArgument("dtype = %s: the spaces are float32 or float64" % dtype)
        if len(agent_names) != 2 or not all(isinstance(n, str) and n for n in agent_names):
            raise InvalidArgument("agent_names must be two non-empty prefixes (pursuers', evaders'), not %r"
                                  % (agent_names,))
        for alias, field in MPE2_ALIASES.items():
            if alias in world_fields:
                if field in world_fields:
                    raise InvalidArgument("%s and %s are the same setting: pass one" % (alias, field))
                world_fields[field] = world_fields.pop(alias)
        # What __init__ was given, which __setstate__ rebuilds the env from (with the world's copy).
        self._init_args = dict(render_mode=render_mode, render_options=dict(render_options or {}),
                               actions=actions, dtype=dtype.name, agent_names=(agent_names[0], agent_names[1]),
                               reward_terms=bool(reward_terms), copy_observations=bool(copy_observations))
        self._attach(World(config, **world_fields))

    # -- construction ----------------------------------------------------------------------------
    def _attach(self, world: World) -> None:
        """Set the env up around `world` from self._init_args."""
        a = self._init_args
        self.world = world
        self.render_mode: Optional[str] = a["render_mode"]
        self.render_options: Dict[str, Any] = dict(a["render_options"])
        self.copy_observations: bool = a["copy_observations"]
        self.actions_format: str = a["actions"]
        self.dtype = np.dtype(a["dtype"])
        self.reward_terms: bool = a["reward_terms"]
        self._setup_agents(a["agent_names"])
        self._setup_spaces()
        self._setup_buffers()
        self._window: Any = None

    def _setup_agents(self, names: Tuple[str, str]) -> None:
        w = self.world
        self.possible_agents: List[str] = (["%s_%d" % (names[0], i) for i in range(w.n_pursuers)] +
                                           ["%s_%d" % (names[1], i) for i in range(w.n_evaders)])
        self.agents: List[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}

    def _setup_spaces(self) -> None:
        w, dt = self.world, self.dtype
        # One space object per agent, returned every time (PettingZoo's API test expects it).
        self._obs_spaces = {a: spaces.Box(-np.inf, np.inf, (int(w.obs_dims[i]),), dtype=dt)
                            for a, i in self._index.items()}
        if self.actions_format == "discrete":
            self._act_spaces = {a: spaces.Discrete(5) for a in self.possible_agents}
        elif self.actions_format == "mpe2_box":
            self._act_spaces = {a: spaces.Box(0.0, 1.0, (5,), dtype=dt) for a in self.possible_agents}
        else:
            self._act_spaces = {a: spaces.Box(-1.0, 1.0, (w.action_dim,), dtype=dt) for a in self.possible_agents}
        self.state_space = spaces.Box(-np.inf, np.inf, (4 * w.n_agents + 2 * w.n_obstacles,), dtype=dt)

    def _setup_buffers(self) -> None:
        w = self.world
        self._u = np.zeros((w.n_agents, w.action_dim))  # the step's u, handed to C
        self._obs = np.zeros((w.n_agents, w.obs_stride))
        self._rewards = np.zeros(w.n_agents)
        self._terms = np.zeros((w.n_agents, w.n_reward_terms))
        # copy_observations=False: read-only views of the buffer C writes into (float64), or of
        # one reused float32 buffer.
        self._obs_out = self._obs if self.dtype == np.float64 else np.zeros_like(self._obs, dtype=self.dtype)
        self._obs_view = readonly(self._obs_out)
        # Runs of agents with the same observation size (the pursuers, the evaders): their rows
        # become views in one zip instead of one slicing per agent.
        self._groups: List[Tuple[List[str], int, int, int]] = []
        for i, a in enumerate(self.possible_agents):
            d = int(w.obs_dims[i])
            if self._groups and self._groups[-1][3] == d:
                names, lo, _, _ = self._groups[-1]
                self._groups[-1] = (names + [a], lo, i + 1, d)
            else:
                self._groups.append(([a], i, i + 1, d))
        self._steps = 0
        self._episode_length = w.episode_length
        self._all_false = dict.fromkeys(self.possible_agents, False)
        self._all_true = dict.fromkeys(self.possible_agents, True)
        # The C calls of step(), bound once: ctypes attribute lookups cost more than the step.
        lib = w._lib
        self._c_step, self._c_observe = lib.dener_world_step, lib.dener_world_observe
        self._c_rewards, self._c_terms = lib.dener_world_rewards_get, lib.dener_world_reward_terms_get
        self._args_u = (address(self._u), self._u.size)
        self._args_obs = (address(self._obs), self._obs.size)
        self._args_rew = (address(self._rewards), self._rewards.size)
        self._args_terms = (address(self._terms), self._terms.size)

    # -- spaces ----------------------------------------------------------------------------------
    def observation_space(self, agent: str) -> Any:
        """The observation space of `agent` (the same object every call)."""
        return self._obs_spaces[agent]

    def action_space(self, agent: str) -> Any:
        """The action space of `agent` (the same object every call)."""
        return self._act_spaces[agent]

    @property
    def observation_spaces(self) -> Dict[str, Any]:
        """{agent: observation space} of every possible agent."""
        return dict(self._obs_spaces)

    @property
    def action_spaces(self) -> Dict[str, Any]:
        """{agent: action space} of every possible agent."""
        return dict(self._act_spaces)

    @property
    def num_agents(self) -> int:
        """The number of live agents (0 between episodes)."""
        return len(self.agents)

    @property
    def max_num_agents(self) -> int:
        """The number of possible agents."""
        return len(self.possible_agents)

    @property
    def unwrapped(self) -> "ParallelEnv":
        """This env (it wraps nothing)."""
        return self

    # -- episode ---------------------------------------------------------------------------------
    def _observations(self, h: int) -> Dict[str, np.ndarray]:
        self._c_observe(h, *self._args_obs)
        if self.copy_observations:
            buf = self._obs.astype(self.dtype)  # one new array; the agents' rows are views of it
        else:
            if self._obs_out is not self._obs:
                np.copyto(self._obs_out, self._obs)  # float32: converted into one reused buffer
            buf = self._obs_view
        obs: Dict[str, np.ndarray] = {}
        for names, lo, hi, d in self._groups:  # iterating a 2-D array's rows is the cheap way to views
            obs.update(zip(names, buf[lo:hi, :d]))
        return obs

    def reset(self, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
              ) -> Tuple[Dict[str, np.ndarray], Dict[str, Dict[str, Any]]]:
        """Start an episode (from `seed` when given: the same seed gives the same episode; else
        the next one of the world's seed stream). Returns (observations, infos). `options` is
        accepted for API compatibility and unused."""
        self.world.reset(seed)
        self.agents = list(self.possible_agents)
        self._steps = 0
        return self._observations(self.world.handle), {a: {} for a in self.agents}

    def _set_actions(self, actions: Dict[str, Any]) -> None:
        """Actions of every live agent into self._u, or InvalidArgument naming the problem."""
        agents = self.agents
        try:
            rows = [actions[a] for a in agents]
        except (KeyError, TypeError):
            rows = None
        if rows is None or len(actions) != len(agents):
            raise InvalidArgument(self._actions_mismatch(actions))
        fmt = self.actions_format
        try:
            a = np.array(rows) if fmt == "discrete" else np.array(rows, dtype=np.float64)
        except (ValueError, TypeError):
            a = None
        if not actions_to_u(fmt, a, self._u):
            raise InvalidArgument(self._bad_action(rows, ACTION_RULES[fmt]))

    def _actions_mismatch(self, actions: Any) -> str:
        if not isinstance(actions, dict):
            return "actions must be a dict {agent: action}, not %s" % type(actions).__name__
        missing = [a for a in self.agents if a not in actions]
        unknown = [str(a) for a in actions if a not in self._index]
        parts = (["missing " + ", ".join(missing)] if missing else []) + (["unknown " + ", ".join(unknown)]
                                                                         if unknown else [])
        return "actions: " + "; ".join(parts)

    def _bad_action(self, rows: List[Any], why: str) -> str:
        """The message for the first action that is not one of the action format's (why says
        what one is)."""
        for agent, r in zip(self.agents, rows):
            try:
                x = np.asarray(r)
            except (ValueError, TypeError):
                return "actions[%r] = %r: %s" % (agent, r, why)
            if self.actions_format == "discrete":
                ok = x.shape == () and x.dtype.kind in "iu" and 0 <= int(x) <= 4
            else:
                ok = x.shape == self.action_space(agent).shape and x.dtype.kind in "iuf"
            if not ok:
                return "actions[%r] = %r: %s" % (agent, r, why)
        return "actions: " + why

    def step(self, actions: Dict[str, Any]) -> Tuple[Dict[str, np.ndarray], Dict[str, float], Dict[str, bool],
                                                      Dict[str, bool], Dict[str, Dict[str, Any]]]:
        """actions: {agent: action} for every live agent. Returns (observations, rewards,
        terminations, truncations, infos), each keyed by the agents that were live."""
        live = self.agents
        if not live:
            raise StateError("the episode is over (or reset() was never called): call reset()")
        self._set_actions(actions)
        h = self.world.handle
        self._c_step(h, *self._args_u)
        self._c_rewards(h, *self._args_rew)
        self._steps += 1
        done = self._steps >= self._episode_length
        observations = self._observations(h)
        rewards = dict(zip(live, self._rewards.tolist()))
        # Every possible agent is live until the episode ends: copies of prebuilt dicts.
        terminations = self._all_false.copy()
        truncations = (self._all_true if done else self._all_false).copy()
        if self.reward_terms:
            self._c_terms(h, *self._args_terms)
            infos = {a: {"reward_terms": dict(zip(TERM_NAMES, t))} for a, t in zip(live, self._terms.tolist())}
        else:
            infos = {a: {} for a in live}
        if done:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """The global state: agent positions [n_agents][2], agent velocities [n_agents][2], then
        obstacle positions [n_obstacles][2], flattened in that order (a new array)."""
        s = self.world.get_state()
        return np.concatenate([s.agent_pos.ravel(), s.agent_vel.ravel(), s.obstacle_pos.ravel()]).astype(self.dtype)

    # -- rendering -------------------------------------------------------------------------------
    def render(self) -> Optional[np.ndarray]:
        """With render_mode "rgb_array": the current state as an (H, W, 3) uint8 image (through
        libdener_render, with render_options). With "human": shows it in a window and returns
        None (a warning says why when no window can be opened). Otherwise None, with a warning."""
        if self.render_mode is None:
            warnings.warn("render() called with render_mode=None: pass render_mode='rgb_array' or 'human'")
            return None
        from .render import render_snapshot
        img = render_snapshot(self.world, **self.render_options)
        if self.render_mode == "rgb_array":
            return img
        self._show(img)
        return None

    def _show(self, img: np.ndarray) -> None:
        from ._window import Window
        if self._window is None:
            self._window = Window.open(self.metadata["name"])  # a _NoWindow with a reason when impossible
        self._window.show(img, 1.0 / self.metadata["render_fps"])

    def close(self) -> None:
        """Close the window (render_mode "human") and free the world; the env is unusable after."""
        if self._window is not None:
            self._window.close()
            self._window = None
        self.world.close()

    # -- copies ----------------------------------------------------------------------------------
    def __getstate__(self) -> Dict[str, Any]:
        return {"init": self._init_args, "world": self.world, "agents": list(self.agents), "steps": self._steps,
                "spaces": (self._obs_spaces, self._act_spaces, self.state_space), "metadata": self.metadata}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self._init_args = dict(state["init"])
        self._attach(state["world"])
        self._obs_spaces, self._act_spaces, self.state_space = state["spaces"]
        self.agents = list(state["agents"])
        self._steps = state["steps"]
        self.metadata = state["metadata"]

    def __str__(self) -> str:
        return str(self.metadata["name"])

    def __repr__(self) -> str:
        return "<dener.ParallelEnv %s>" % ", ".join(self.possible_agents)
