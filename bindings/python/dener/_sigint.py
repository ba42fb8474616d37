"""Ctrl-C during a long C call that calls back into Python (Trainer.train, Policy.evaluate): no
KeyboardInterrupt may fire inside a ctypes callback, so SIGINT only sets a flag that the callback
reads to ask the library to stop; the caller raises KeyboardInterrupt once the C call returned."""
from __future__ import annotations

import signal
import threading
from types import FrameType
from typing import Any, Callable, Optional, Union


class SigintFlag:
    """Replaces the default SIGINT handler by one that only records the signal, while a C call
    that calls back into Python runs. Only in the main thread, and only when the handler is
    Python's default one (a program's own handler is left alone)."""

    def __init__(self) -> None:
        self.caught = False
        self._old: Union[Callable[[int, Optional[FrameType]], Any], int, None] = None

    def __enter__(self) -> SigintFlag:
        if threading.current_thread() is threading.main_thread() and \
                signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            self._old = signal.signal(signal.SIGINT, self._on_sigint)
        return self

    def _on_sigint(self, signum: int, frame: Optional[FrameType]) -> None:
        self.caught = True

    def __exit__(self, *exc: Any) -> None:
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
            self._old = None
