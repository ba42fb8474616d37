"""NumPy helpers: caller-owned output buffers and checked input arrays."""
import numpy as np

from .errors import InvalidArgument


def readonly(buf):
    """A read-only view of an owned buffer: the same memory (zero-copy), but the user cannot
    write into what the next C call will overwrite anyway."""
    v = buf.view()
    v.flags.writeable = False
    return v


def as_input(x, shape, name, dtype=np.float64):
    """x as a C-contiguous array of `dtype` and exactly `shape` (or that many values flat).
    An array that already is one is passed as it is, without a copy."""
    a = np.ascontiguousarray(x, dtype=dtype)
    if a.shape != shape:
        n = int(np.prod(shape))
        if a.ndim == 1 and a.size == n:
            return a.reshape(shape)
        raise InvalidArgument("%s has shape %s, expected %s" % (name, a.shape, shape))
    return a


def address(a):
    """The data address of an array for a void* argument."""
    return a.ctypes.data
