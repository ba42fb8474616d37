"""ParallelEnv: a World behind PettingZoo's parallel API conventions, without importing
PettingZoo or Gymnasium, so it drops into existing MARL code:

    env = dener.ParallelEnv(n_pursuers=3, protocol="knn")
    observations, infos = env.reset(seed=42)
    while env.agents:
        actions = {agent: env.action_space(agent).sample() for agent in env.agents}
        observations, rewards, terminations, truncations, infos = env.step(actions)
    env.close()

Agents are "pursuer_0" .. "pursuer_{P-1}", then "evader_0" ..; actions are u in [-1, 1]^2
(clipped to the action space: the physics would not clip them); an episode ends by truncation
after episode_length steps (no agent terminates earlier); infos[agent]["reward_terms"] has the
step's Table I terms by name. Observations are copies by default (copy_observations=False gives
read-only views of the world's buffer, overwritten by the next step).
"""
import warnings

import numpy as np

from ._records import TERM_NAMES
from .errors import InvalidArgument, StateError
from .world import World


class Box:
    """A description of a box-shaped space, duck-typed like gymnasium.spaces.Box: shape, low,
    high, dtype, sample(), contains(), seed()."""

    def __init__(self, low, high, shape, dtype=np.float64):
        self.shape = tuple(int(n) for n in shape)
        self.dtype = np.dtype(dtype)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        """Seed sample()'s generator."""
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        """Uniform within finite bounds; standard normal along unbounded axes (as Gymnasium)."""
        finite = np.isfinite(self.low) & np.isfinite(self.high)
        u = self._rng.uniform(np.where(finite, self.low, 0.0), np.where(finite, self.high, 1.0))
        return np.where(finite, u, self._rng.standard_normal(self.shape)).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    __contains__ = contains

    def __eq__(self, other):
        return (isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))

    def __repr__(self):
        lo, hi = self.low.flat[0] if self.low.size else 0, self.high.flat[0] if self.high.size else 0
        return "Box(%s, %s, %s, %s)" % (lo, hi, self.shape, self.dtype)


class ParallelEnv:
    """PettingZoo-style parallel environment over one World (see the module docstring).
    ``ParallelEnv(config=None, render_mode=None | "rgb_array", render_options=None,
    copy_observations=True, **world_overrides)``."""

    metadata = {"name": "dener_pursuit_v0", "render_modes": ["rgb_array"], "is_parallelizable": True,
                "render_fps": 10}

    def __init__(self, config=None, *, render_mode=None, render_options=None, copy_observations=True,
                 **world_overrides):
        if render_mode not in (None, "rgb_array"):
            raise InvalidArgument("render_mode = %r is not one of None, 'rgb_array' (rendering is offscreen)"
                                  % (render_mode,))
        self.world = World(config, **world_overrides)
        w = self.world
        self.render_mode = render_mode
        self.render_options = dict(render_options or {})
        self.copy_observations = copy_observations
        self.possible_agents = (["pursuer_%d" % i for i in range(w.n_pursuers)] +
                                ["evader_%d" % i for i in range(w.n_evaders)])
        self.agents = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        # One space object per agent, returned every time (PettingZoo's API test expects it).
        self._obs_spaces = {a: Box(-np.inf, np.inf, (int(w.obs_dims[i]),)) for a, i in self._index.items()}
        self._act_spaces = {a: Box(-1.0, 1.0, (w.action_dim,)) for a in self.possible_agents}
        self.state_space = Box(-np.inf, np.inf, (4 * w.n_agents + 2 * w.n_obstacles,))
        self._actions = np.zeros((w.n_agents, w.action_dim))
        self._steps = 0

    # -- spaces --------------------------------------------------------------------------------
    def observation_space(self, agent):
        return self._obs_spaces[agent]

    def action_space(self, agent):
        return self._act_spaces[agent]

    @property
    def observation_spaces(self):
        return dict(self._obs_spaces)

    @property
    def action_spaces(self):
        return dict(self._act_spaces)

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    @property
    def unwrapped(self):
        return self

    # -- episode -------------------------------------------------------------------------------
    def _observations(self):
        obs = self.world.observations()
        dims = self.world.obs_dims
        if self.copy_observations:
            return {a: obs[i, :dims[i]].copy() for a, i in self._index.items()}
        return {a: obs[i, :dims[i]] for a, i in self._index.items()}

    def reset(self, seed=None, options=None):
        """Start an episode (from `seed` when given: the same seed gives the same episode).
        Returns (observations, infos). `options` is accepted for API compatibility and unused."""
        self.world.reset(seed)
        self.agents = list(self.possible_agents)
        self._steps = 0
        return self._observations(), {a: {} for a in self.agents}

    def step(self, actions):
        """actions: {agent: u (2 values)} for every live agent. Returns (observations, rewards,
        terminations, truncations, infos), each keyed by the agents that were live."""
        if not self.agents:
            raise StateError("the episode is over (or reset() was never called): call reset()")
        missing = [a for a in self.agents if a not in actions]
        unknown = [a for a in actions if a not in self._index]
        if missing or unknown:
            raise InvalidArgument("actions: " + "; ".join(
                part for part in ("missing " + ", ".join(missing) if missing else "",
                                  "unknown " + ", ".join(map(str, unknown)) if unknown else "") if part))
        for a, u in actions.items():
            u = np.asarray(u, dtype=np.float64)
            if u.shape != (self.world.action_dim,):
                raise InvalidArgument("actions[%r] has shape %s, expected (%d,)" % (a, u.shape, self.world.action_dim))
            self._actions[self._index[a]] = u
        np.clip(self._actions, -1.0, 1.0, out=self._actions)
        _, rew = self.world.step(self._actions)
        terms = self.world.reward_terms()
        self._steps += 1
        live = self.agents
        done = self._steps >= self.world.episode_length
        rewards = {a: float(rew[self._index[a]]) for a in live}
        terminations = {a: False for a in live}
        truncations = {a: done for a in live}
        infos = {a: {"reward_terms": dict(zip(TERM_NAMES, terms[self._index[a]].tolist()))} for a in live}
        observations = self._observations()
        if done:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def state(self):
        """The global state: agent positions [n_agents][2], agent velocities [n_agents][2], then
        obstacle positions [n_obstacles][2], flattened in that order (a copy)."""
        s = self.world.get_state()
        return np.concatenate([s.agent_pos.ravel(), s.agent_vel.ravel(), s.obstacle_pos.ravel()])

    def render(self):
        """With render_mode "rgb_array": the current state as an (H, W, 3) uint8 image (through
        libdener_render, with render_options). Otherwise None, with a warning."""
        if self.render_mode is None:
            warnings.warn("render() called with render_mode=None: pass render_mode='rgb_array'")
            return None
        from .render import render_snapshot
        return render_snapshot(self.world, **self.render_options)

    def close(self):
        self.world.close()

    def __repr__(self):
        return "<dener.ParallelEnv %s>" % ", ".join(self.possible_agents)
