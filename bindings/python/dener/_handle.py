"""The lifetime of a C handle a Python object owns (World, VecEnv, Trainer, Policy, Recorder,
Deployment): `handle` raises StateError once closed; close() is idempotent and runs on `with`
exit and on garbage collection."""
from .errors import StateError


class OwnedHandle:
    _kind = "object"  # the class's name in "this <kind> is closed"
    _destroy = None   # the dener_*_destroy function's name in the library

    @property
    def handle(self):
        """The C handle (an int), for calling the C ABI directly."""
        if self._h is None:
            raise StateError(self._closed_message())
        return self._h

    def _closed_message(self):
        return f"this {self._kind} is closed"

    def _release(self, h):
        getattr(self._lib, self._destroy)(h)

    def close(self):
        """Destroy the C object now. Idempotent."""
        h, self._h = getattr(self, "_h", None), None
        if h is not None:
            self._release(h)

    def __del__(self):
        self.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
