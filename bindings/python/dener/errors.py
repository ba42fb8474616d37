"""Exceptions: one class per dener_status code, all derived from dener.Error.

A failing C call raises the class of its status with the library's message
(dener_last_error(), or dener_render_last_error() for the renderer), which names the C
function and the offending field, e.g.
``dener_world_create: invalid world config: n_pursuers = 0 must be in [1, 10000]``.
The binding raises the same classes for mistakes it catches before calling C (a wrong array
shape, an unknown enum name), with messages in the same style.
"""
from __future__ import annotations

from typing import Dict, Optional, Type

# The status codes of dener.h (DENER_OK and DENER_ERR_*).
OK = 0
ERR_INVALID_ARGUMENT = -1
ERR_NULL_POINTER = -2
ERR_BUFFER_TOO_SMALL = -3
ERR_STRUCT_SIZE = -4
ERR_OUT_OF_MEMORY = -5
ERR_IO = -6
ERR_FORMAT = -7
ERR_STATE = -8
ERR_INTERNAL = -9

_STATUS_NAMES: Dict[int, str] = {
    OK: "DENER_OK",
    ERR_INVALID_ARGUMENT: "DENER_ERR_INVALID_ARGUMENT",
    ERR_NULL_POINTER: "DENER_ERR_NULL_POINTER",
    ERR_BUFFER_TOO_SMALL: "DENER_ERR_BUFFER_TOO_SMALL",
    ERR_STRUCT_SIZE: "DENER_ERR_STRUCT_SIZE",
    ERR_OUT_OF_MEMORY: "DENER_ERR_OUT_OF_MEMORY",
    ERR_IO: "DENER_ERR_IO",
    ERR_FORMAT: "DENER_ERR_FORMAT",
    ERR_STATE: "DENER_ERR_STATE",
    ERR_INTERNAL: "DENER_ERR_INTERNAL",
}


class Error(Exception):
    """A failed dener call. ``status`` is the dener_status (None for errors that are not a C
    status, such as a library that cannot be loaded); ``message`` is the C message."""

    status: Optional[int] = None

    def __init__(self, message: str, status: Optional[int] = None) -> None:
        super().__init__(message)
        self.message = message
        if status is not None:
            self.status = status

    @property
    def status_name(self) -> Optional[str]:
        """The constant's name, e.g. "DENER_ERR_BUFFER_TOO_SMALL" (None without a status)."""
        if self.status is None:
            return None
        return _STATUS_NAMES.get(self.status, "DENER_ERR_UNKNOWN")


# Where a built-in exception means the same thing, the class derives from it too, so code
# that catches ValueError, OSError or MemoryError keeps working.
class InvalidArgument(Error, ValueError):
    """A value out of range, NaN/Inf, an unknown enum, a wrong shape."""
    status = ERR_INVALID_ARGUMENT


class NullPointer(Error):
    """A required pointer or handle was NULL (in Python: a closed object)."""
    status = ERR_NULL_POINTER


class BufferTooSmall(Error, ValueError):
    """A buffer holds fewer elements than the call needs."""
    status = ERR_BUFFER_TOO_SMALL


class StructSizeError(Error):
    """struct_size is not one the library knows (binding and library disagree)."""
    status = ERR_STRUCT_SIZE


class OutOfMemory(Error, MemoryError):
    """The library could not allocate what the call needs."""
    status = ERR_OUT_OF_MEMORY


class IoError(Error, OSError):
    """A file could not be read or written."""
    status = ERR_IO


class FormatError(Error, ValueError):
    """A file is truncated, corrupt, or of the wrong version or shape."""
    status = ERR_FORMAT


class StateError(Error):
    """The call is not valid in the object's current state."""
    status = ERR_STATE


class InternalError(Error):
    """A bug in dener; please report it with the message."""
    status = ERR_INTERNAL


class LibraryError(Error, ImportError):
    """libdener (or libdener_render) cannot be found or loaded, or is not a dener library."""


class AbiVersionError(LibraryError):
    """The loaded library has a different ABI major than the one this package was written for."""


class RenderUnavailable(LibraryError):
    """libdener_render is not installed or cannot be loaded: rendering is unavailable."""


_BY_STATUS: Dict[Optional[int], Type[Error]] = {
    cls.status: cls for cls in (InvalidArgument, NullPointer, BufferTooSmall, StructSizeError, OutOfMemory, IoError,
                                FormatError, StateError, InternalError)}


def error_for_status(status: int, message: str) -> Error:
    """The exception for a non-OK status (Error itself for a code this package does not know)."""
    cls = _BY_STATUS.get(status)
    if cls is None:
        return Error(message, status)
    return cls(message)
