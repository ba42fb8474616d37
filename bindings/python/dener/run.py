"""Run: a training run in a directory, by the library (dener_run_*), as `dener train` makes it:

    run = dener.Run.create("runs/knn", dener.WorldConfig(protocol="knn"),
                           dener.TrainerConfig(n_worlds=4), episodes=2000, checkpoint_every=500)
    run.train()                        # metrics.csv, checkpoints, policy.safetensors
    report = run.evaluate()            # eval.json; the run config's eval_episodes and eval_seed
    run.close()

    run = dener.Run.open("runs/knn", episodes=4000)   # continue from its checkpoint
    run.train()

The directory holds config.toml, run.json, metrics.csv, checkpoint.safetensors,
policy.safetensors and eval.json (dener.h, "Runs"); files are crash-safe and a run continued
with Run.open goes on exactly as if it had not stopped.

Training runs inside one C call, as Trainer.train: callback(metrics) after every finished
episode (its row is in metrics.csv already; metrics.elapsed_seconds is the run's); a true return
value stops training after that step's episodes, and the library still writes the final
checkpoint and the policy (info().stopped is then True). An exception raised by the callback
stops training the same way and is raised again after the C call; Ctrl-C too
(KeyboardInterrupt, within about a second: the library polls for it between vector steps and
update rounds), so an interrupted run can always be continued with Run.open. Ctrl-C mid-episode
(its end over 0.5 s away) writes no checkpoint or policy: the newest checkpoint is the run's
last consistent state, and Run.open continues from it (without one, from episode 0).
"""
from __future__ import annotations

import ctypes as C
import json
from typing import TYPE_CHECKING, Any, Dict, NamedTuple, Optional, Union

import numpy as np

from . import _lib
from . import _records as R
from . import _structs as S
from ._handle import OwnedHandle
from ._episodes import call_with_episodes, call_with_progress
from .config import RunConfig, TrainerConfig, WorldConfig
from .errors import InvalidArgument
from .evaluate import _SUMMARY_FIELDS, EvalReport, _integer
from .world import World

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ._episodes import EpisodeCallback, ProgressCallback
    from ._lib import Library, PathArg


class RunInfo(NamedTuple):
    """dener_run_info: dir, episodes, start_episode, metrics_rows, checkpoint_episode,
    checkpoint_replay, stopped (a bool), elapsed_seconds, checkpoint_seconds, and where this
    handle's training time went: time_act_seconds, time_env_seconds, time_store_seconds,
    time_update_seconds, time_episode_seconds, time_checkpoint_seconds, time_logging_seconds."""
    dir: str
    episodes: int
    start_episode: int
    metrics_rows: int
    checkpoint_episode: int
    checkpoint_replay: int
    stopped: bool
    elapsed_seconds: float
    checkpoint_seconds: float
    time_act_seconds: float
    time_env_seconds: float
    time_store_seconds: float
    time_update_seconds: float
    time_episode_seconds: float
    time_checkpoint_seconds: float
    time_logging_seconds: float


R._check_fields(RunInfo, S.RunInfo)

# A world argument: a WorldConfig, a dict of its fields, a World (its config) or None (defaults).
WorldArg = Union[World, WorldConfig, Dict[str, Any], None]
# A run.json note: a dict, a JSON object's text, or None.
Note = Union[Dict[str, Any], str, None]


def _note(note: Note) -> Optional[bytes]:
    """A note as the C call takes it: None, a JSON object's text, or a dict made into one."""
    if note is None:
        return None
    if isinstance(note, dict):
        note = json.dumps(note)
    if not isinstance(note, str):
        raise TypeError("note must be a dict, a JSON object's text or None, not %s" % type(note).__name__)
    return note.encode("utf-8")


def _world_config(world: WorldArg) -> WorldConfig:
    return world.config if isinstance(world, World) else WorldConfig._coerce(world, {})


class Run(OwnedHandle):
    """A run directory's handle: make one with Run.create or Run.open (not the constructor)."""

    _kind, _destroy = "Run", "dener_run_destroy"

    _trainer: Optional[int]

    def __init__(self) -> None:
        raise TypeError("use Run.create(dir, ...) or Run.open(dir, ...)")

    @classmethod
    def _adopt(cls, lib: Library, handle: Optional[int]) -> Run:
        r = cls.__new__(cls)
        r._lib, r._h = lib, handle
        t = C.c_void_p()
        lib.dener_run_trainer_get(handle, C.byref(t))
        r._trainer = t.value  # borrowed: freed with the run
        return r

    @classmethod
    def create(cls, directory: PathArg, world: WorldArg = None,
               trainer: Union[TrainerConfig, Dict[str, Any], None] = None,
               config: Union[RunConfig, Dict[str, Any], None] = None, note: Note = None, **run_overrides: Any) -> Run:
        """A new run in `directory` (made if needed; one that holds a run already is a
        StateError). world: a WorldConfig, a dict or a World; trainer: a TrainerConfig or a dict;
        config: a RunConfig or a dict, with keyword overrides (episodes=2000, ...); note: a dict
        (or JSON object text) whose keys run.json gets."""
        wcfg = _world_config(world)
        tcfg = TrainerConfig._coerce(trainer, {})
        rcfg = RunConfig._coerce(config, run_overrides)
        lib = _lib.dener_lib()
        h = C.c_void_p()
        lib.dener_run_create(_lib.path_arg(directory), C.byref(wcfg.c), C.byref(tcfg.c), C.byref(rcfg.c), _note(note),
                             C.byref(h))
        return cls._adopt(lib, h.value)

    @classmethod
    def open(cls, directory: PathArg, config: Union[RunConfig, Dict[str, Any], None] = None, note: Note = None,
             **run_overrides: Any) -> Run:
        """The run in `directory`, to continue from its checkpoint (world and trainer configs are
        the checkpoint's). config/run_overrides: the run config (episodes may grow); neither:
        the one run.json records. Opening writes nothing until train()."""
        lib = _lib.dener_lib()
        rcfg = None if config is None and not run_overrides else RunConfig._coerce(config, run_overrides)
        h = C.c_void_p()
        lib.dener_run_open(_lib.path_arg(directory), None if rcfg is None else C.byref(rcfg.c), _note(note), C.byref(h))
        return cls._adopt(lib, h.value)

    def close(self) -> None:
        """Destroy the handle now (the files stay). Idempotent."""
        self._trainer = None
        super().close()

    # -- training ------------------------------------------------------------------------------
    def train(self, until: Optional[int] = None, callback: Optional[EpisodeCallback] = None) -> RunInfo:
        """Train until `until` episodes of the run have finished (None: the run config's
        episodes), then write the final checkpoint and the policy. Returns info()."""
        until = 0 if until is None else _integer(until, "until", 1, 2**63 - 1)
        raised, caught = call_with_episodes(
            lambda c_callback: self._lib.dener_run_train(self.handle, until, c_callback, None), callback,
            self._trainer)
        if raised:
            raise raised
        if caught:
            raise KeyboardInterrupt
        return self.info()

    def evaluate(self, episodes: Optional[int] = None, seed: Optional[int] = None,
                 progress: Optional[ProgressCallback] = None) -> EvalReport:
        """Evaluate policy.safetensors and write eval.json; episodes and seed default to the run
        config's eval_episodes and eval_seed. Returns a dener.EvalReport (without per-episode
        rows: eval.json has them). progress(episode, episodes) as in Policy.evaluate."""
        cfg = None
        if episodes is not None or seed is not None:
            rc = self.config
            cfg = S.EvalConfig()
            self._lib.dener_eval_config_default(C.byref(cfg), C.sizeof(cfg))
            cfg.episodes = _integer(rc.eval_episodes if episodes is None else episodes, "episodes", -2**63, 2**63 - 1)
            cfg.seed = _integer(rc.eval_seed if seed is None else seed, "seed", 0, 2**64 - 1)
        report = S.sized(S.EvalReport)
        call_with_progress(
            lambda c_poll: self._lib.dener_run_evaluate(self.handle, None if cfg is None else C.byref(cfg),
                                                        C.byref(report), c_poll, None),
            progress)
        return EvalReport(**{f: getattr(report, f) for f in _SUMMARY_FIELDS})

    # -- state ---------------------------------------------------------------------------------
    def info(self) -> RunInfo:
        """RunInfo: the directory, episodes, checkpoint, stopped, elapsed seconds (dener.h)."""
        i = S.sized(S.RunInfo)
        self._lib.dener_run_info_get(self.handle, C.byref(i))
        values = {f: getattr(i, f) for f in RunInfo._fields}
        values["dir"] = i.dir.decode("utf-8", "surrogateescape")
        values["stopped"] = bool(i.stopped)
        return RunInfo(**values)

    @property
    def directory(self) -> str:
        """The run's directory (info().dir)."""
        return self.info().dir

    @property
    def config(self) -> RunConfig:
        """The RunConfig the run trains with."""
        c = RunConfig()
        self._lib.dener_run_config_get(self.handle, C.byref(c.c))
        return c

    def get_config(self) -> tuple[WorldConfig, TrainerConfig]:
        """(WorldConfig, TrainerConfig) of the run's trainer."""
        self.handle  # noqa: B018 - raises StateError once closed
        w, t = WorldConfig(), TrainerConfig()
        self._lib.dener_trainer_config_get(self._trainer, C.byref(w.c), C.byref(t.c))
        return w, t

    def progress(self) -> R.Progress:
        """Progress(episodes, env_steps, update_rounds) of the run's trainer."""
        self.handle  # noqa: B018
        e, s, u = C.c_int64(), C.c_int64(), C.c_int64()
        self._lib.dener_trainer_progress_get(self._trainer, C.byref(e), C.byref(s), C.byref(u))
        return R.Progress(e.value, s.value, u.value)


def report_json(policy_name: str, world: WorldArg, report: EvalReport, per_episode: ArrayLike) -> str:
    """eval.json's text (dener_eval_report_json) for an evaluation of `policy_name` in `world`
    (a WorldConfig or dict): report a dener.EvalReport, per_episode its structured array."""
    lib = _lib.dener_lib()
    wcfg = _world_config(world)
    rep = S.sized(S.EvalReport)
    for f in _SUMMARY_FIELDS:
        setattr(rep, f, getattr(report, f))
    rows = np.ascontiguousarray(per_episode)
    if rows.dtype != np.dtype(S.EvalEpisode):
        raise InvalidArgument("per_episode must be an array of dener.EPISODE_DTYPE rows")
    n = C.c_size_t()
    lib.dener_eval_report_json(policy_name.encode("utf-8"), C.byref(wcfg.c), C.byref(rep), rows.ctypes.data,
                               rows.size, None, 0, C.byref(n))
    buf = C.create_string_buffer(n.value + 1)
    lib.dener_eval_report_json(policy_name.encode("utf-8"), C.byref(wcfg.c), C.byref(rep), rows.ctypes.data,
                               rows.size, buf, len(buf), None)
    return buf.value.decode("utf-8")
