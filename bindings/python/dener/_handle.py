"""The lifetime of a C handle a Python object owns (World, VecEnv, Trainer, Policy, Recorder,
Deployment): `handle` raises StateError once closed; close() is idempotent and runs on `with`
exit and on garbage collection."""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar, Optional, TypeVar

from .errors import StateError

if TYPE_CHECKING:
    from ._lib import Library

_Self = TypeVar("_Self", bound="OwnedHandle")


class OwnedHandle:
    """Base of the classes that own one C object: the handle, close(), and `with` support."""

    _kind: ClassVar[str] = "object"  # the class's name in "this <kind> is closed"
    _destroy: ClassVar[str] = ""     # the dener_*_destroy function's name in the library
    _h: Optional[int]
    _lib: Library

    @property
    def handle(self) -> int:
        """The C handle (an int), for calling the C ABI directly."""
        if self._h is None:
            raise StateError(self._closed_message())
        return self._h

    def _closed_message(self) -> str:
        return f"this {self._kind} is closed"

    def _release(self, h: int) -> None:
        getattr(self._lib, self._destroy)(h)

    def close(self) -> None:
        """Destroy the C object now. Idempotent."""
        h, self._h = getattr(self, "_h", None), None
        if h is not None:
            self._release(h)

    def __del__(self) -> None:
        self.close()

    def __enter__(self: _Self) -> _Self:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
