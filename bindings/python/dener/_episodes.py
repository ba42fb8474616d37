"""One long C call that reports finished episodes to Python (dener_trainer_train, dener_run_train):
the ctypes callback around the user's callback, with Ctrl-C and exceptions turned into a stop
request, since nothing may escape into C (a ctypes callback would only print it and return 0)."""
from __future__ import annotations

from typing import Any, Callable, List, Optional, Tuple

from . import _lib
from . import _records as R
from ._sigint import SigintFlag


EpisodeCallback = Callable[[R.EpisodeMetrics], Any]
ProgressCallback = Callable[[int, int], Any]


def call_with_episodes(c_call: Callable[[Any], Any], callback: Optional[EpisodeCallback],
                       trainer: Optional[int]) -> Tuple[Optional[BaseException], bool]:
    """Runs c_call(c_callback). `callback` (may be None) gets one dener.EpisodeMetrics record per
    finished episode; a true return stops training. `trainer` (the dener_trainer* trained) gets
    a stop callback for the call (dener_trainer_stop_callback_set), polled by the library between
    vector steps and update rounds: it lets Python run its SIGINT handler, so Ctrl-C stops
    training within about a second even inside a long episode. Returns (the first exception the
    callback raised or None, whether Ctrl-C came); the caller raises them once its own cleanup
    is done."""
    raised: List[BaseException] = []

    def on_poll(user: Any) -> int:
        # Python runs the SIGINT handler (which sets sigint.caught) when the library calls back;
        # a program's own handler may raise here instead, which must not reach ctypes either.
        try:
            return 1 if raised or sigint.caught else 0
        except BaseException as e:  # noqa: B902 - KeyboardInterrupt and SystemExit too
            raised.append(e)
            return 1

    def on_episode(metrics_p: Any, user: Any) -> int:
        try:
            if raised or sigint.caught:
                return 1
            if callback is None:
                return 0
            return 1 if callback(R.to_record(R.EpisodeMetrics, metrics_p.contents)) else 0
        except BaseException as e:  # noqa: B902 - KeyboardInterrupt and SystemExit too
            raised.append(e)
            return 1

    c_callback = _lib.EPISODE_CALLBACK(on_episode)  # kept alive for the whole call
    c_poll = _lib.STOP_CALLBACK(on_poll)
    lib = _lib.dener_lib()
    with SigintFlag() as sigint:
        lib.dener_trainer_stop_callback_set(trainer, c_poll, None)
        try:
            c_call(c_callback)
        finally:
            # A NULL callback (typeshed's CFUNCTYPE wants an argument; ctypes takes none).
            lib.dener_trainer_stop_callback_set(trainer, _lib.STOP_CALLBACK(), None)  # type: ignore[call-overload]
    return (raised[0] if raised else None), sigint.caught


def call_with_progress(c_call: Callable[[Any], Any], progress: Optional[ProgressCallback]) -> None:
    """Runs c_call(c_poll) for an evaluation (dener_policy_evaluate, dener_run_evaluate).
    `progress` (may be None) gets (episode, total) per finished episode; a true return stops it.
    The first exception it raised, else KeyboardInterrupt on Ctrl-C, is raised after the call,
    in place of the error the stopped call returned."""
    raised: List[BaseException] = []

    def poll(episode: int, total: int, user: Any) -> int:
        try:
            if raised or sigint.caught:
                return 1
            return 1 if progress is not None and progress(episode, total) else 0
        except BaseException as e:  # noqa: B902 - KeyboardInterrupt and SystemExit too
            raised.append(e)
            return 1

    c_poll = _lib.EVAL_CALLBACK(poll)  # kept alive for the whole call
    with SigintFlag() as sigint:
        try:
            c_call(c_poll)
        except Exception:
            if not raised and not sigint.caught:
                raise
    if raised:
        raise raised[0]
    if sigint.caught:
        raise KeyboardInterrupt
