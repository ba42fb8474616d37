"""NumPy helpers: caller-owned output buffers and checked input arrays, and the array types of
the package's annotations."""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, Tuple

import numpy as np

from .errors import InvalidArgument

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, DTypeLike, NDArray

    Float64Array = NDArray[np.float64]
    Int32Array = NDArray[np.int32]
    UInt8Array = NDArray[np.uint8]
    BoolArray = NDArray[np.bool_]
    StructArray = NDArray[np.void]  # a structured array (SETPOINT_DTYPE, EPISODE_DTYPE rows)


def readonly(buf: NDArray[Any]) -> NDArray[Any]:
    """A read-only view of an owned buffer: the same memory (zero-copy), but the user cannot
    write into what the next C call will overwrite anyway."""
    v = buf.view()
    v.flags.writeable = False
    return v


def as_input(x: ArrayLike, shape: Tuple[int, ...], name: str, dtype: DTypeLike = np.float64) -> NDArray[Any]:
    """x as a C-contiguous array of `dtype` and exactly `shape` (or that many values flat).
    An array that already is one is passed as it is, without a copy."""
    a = np.ascontiguousarray(x, dtype=dtype)
    if a.shape != shape:
        n = int(np.prod(shape))
        if a.ndim == 1 and a.size == n:
            return a.reshape(shape)
        raise InvalidArgument("%s has shape %s, expected %s" % (name, a.shape, shape))
    return a


def address(a: NDArray[Any]) -> int:
    """The data address of an array for a void* argument."""
    return int(a.ctypes.data)
