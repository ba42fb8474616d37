"""VecParallelEnv: many copies of a ParallelEnv's world stepped together in C threads
(dener_vecenv), with arrays in and out instead of dicts: what a learner that batches over
environments wants, without a Python loop per env or per agent.

    venv = dener.VecParallelEnv(num_envs=64, n_pursuers=10, protocol="knn")
    obs, infos = venv.reset(seed=0)                  # [num_envs][n_agents][obs_stride]
    obs, rewards, terminations, truncations, infos = venv.step(actions)  # actions [E][A][2]

Agents are indexed in possible_agents' order along axis 1; each agent's observation is the
first observation_space(agent).shape[0] values of its row (rows are zero-padded to obs_stride).
Episodes reset automatically in the step that ends them (Gymnasium's "same-step" autoreset):
truncations[e] is True for every agent then, obs[e] is the new episode's first observation and
infos["final_observation"][e] the last one of the episode that ended. Results do not depend on
n_threads. With the default float64 the arrays are read-only views of buffers the C library
writes into (zero-copy, overwritten by the next call); dtype=float32 converts into one reused
buffer per output. actions and dtype take the values ParallelEnv takes.
"""
from __future__ import annotations

from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from .errors import InvalidArgument
from .parallel_env import ACTION_RULES, ACTION_SHAPES, ParallelEnv, actions_to_u
from .vecenv import VecEnv


class VecParallelEnv:
    """num_envs worlds as one batched, PettingZoo-flavoured environment (see the module docstring).

    ``VecParallelEnv(config=None, *, num_envs=8, n_threads=None, actions="force",
    continuous_actions=None, dtype=np.float64, agent_names=("pursuer", "evader"), **world_fields)``.
    """

    def __init__(self, config: Any = None, *, num_envs: int = 8, n_threads: Optional[int] = None,
                 actions: str = "force", continuous_actions: Optional[bool] = None, dtype: Any = np.float64,
                 agent_names: Sequence[str] = ("pursuer", "evader"), **world_fields: Any):
        # One ParallelEnv describes the agents and spaces (and checks the arguments), exactly as
        # a single env would have them.
        self._single = ParallelEnv(config, actions=actions, continuous_actions=continuous_actions, dtype=dtype,
                                   agent_names=agent_names, **world_fields)
        self.vecenv = VecEnv(self._single.world.config, n_worlds=num_envs, n_threads=n_threads)
        v = self.vecenv
        self.num_envs: int = v.n_worlds
        self.possible_agents = list(self._single.possible_agents)
        self.agents = list(self.possible_agents)
        self.obs_dims = self._single.world.obs_dims
        self.obs_stride: int = v.obs_stride
        self.dtype = self._single.dtype
        self.actions_format = self._single.actions_format
        self.metadata = dict(self._single.metadata)
        self._u = np.zeros((v.n_worlds, v.n_agents, v.action_dim))
        f32 = self.dtype == np.float32
        self._obs32 = np.zeros((v.n_worlds, v.n_agents, v.obs_stride), dtype=np.float32) if f32 else None
        self._final32 = np.zeros_like(self._obs32) if f32 else None
        self._terminations = np.zeros((v.n_worlds, v.n_agents), dtype=bool)
        self._truncations = np.zeros((v.n_worlds, v.n_agents), dtype=bool)
        self._terminations.flags.writeable = False

    def observation_space(self, agent: str) -> Any:
        """One env's observation space of `agent` (ParallelEnv's)."""
        return self._single.observation_space(agent)

    def action_space(self, agent: str) -> Any:
        """One env's action space of `agent` (ParallelEnv's)."""
        return self._single.action_space(agent)

    @property
    def num_agents(self) -> int:
        """Agents per env (all are live all the time)."""
        return len(self.agents)

    def _out(self, a: np.ndarray, buf: Optional[np.ndarray]) -> np.ndarray:
        if buf is None:
            return a
        np.copyto(buf, a)
        return buf

    def reset(self, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
              ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Reset every env (env e's seed stream restarts from (seed, e); None: the config's
        seed). Returns (observations [num_envs][n_agents][obs_stride], infos {})."""
        obs = self.vecenv.reset(seed)
        return self._out(obs, self._obs32), {}

    def _set_actions(self, actions: Any) -> None:
        fmt = self.actions_format
        # No dtype for discrete actions: a float array must be refused, not truncated.
        a = np.asarray(actions) if fmt == "discrete" else np.asarray(actions, dtype=np.float64)
        if not actions_to_u(fmt, a, self._u):
            want = self._u.shape[:-1] + ACTION_SHAPES[fmt]
            raise InvalidArgument("actions has shape %s, expected %s (%s actions: %s)"
                                  % (a.shape, want, fmt, ACTION_RULES[fmt]))

    def step(self, actions: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        """Step every env with actions [num_envs][n_agents][2] ("force"), [num_envs][n_agents]
        ("discrete") or [num_envs][n_agents][5] ("mpe2_box"). Returns (observations, rewards
        [num_envs][n_agents], terminations, truncations (bool [num_envs][n_agents]), infos
        {"final_observation": [num_envs][n_agents][obs_stride], "reward_terms": [num_envs][n_agents][5]})."""
        self._set_actions(actions)
        s = self.vecenv.step(self._u)
        self._truncations[:] = s.done[:, None]
        truncations = self._truncations.view()
        truncations.flags.writeable = False
        infos = {"final_observation": self._out(s.final_obs, self._final32), "reward_terms": s.terms}
        return self._out(s.obs, self._obs32), s.rewards, self._terminations, truncations, infos

    def close(self) -> None:
        """Free the worlds."""
        self.vecenv.close()
        self._single.close()

    def __repr__(self) -> str:
        return "<dener.VecParallelEnv %d envs of %s>" % (self.num_envs, ", ".join(self.possible_agents))
