"""The spaces of dener's environments: Gymnasium's own classes when Gymnasium is importable,
otherwise minimal stand-ins with the same constructor, methods and return types, so that the
binding has no hard dependency on Gymnasium and code written for Gymnasium spaces still runs.

    from dener import spaces
    spaces.Box, spaces.Discrete, spaces.Space      # gymnasium.spaces.* or the stand-ins
    spaces.flatdim(space), spaces.flatten(space, x), spaces.unflatten(space, x)
    spaces.GYMNASIUM                               # True when they are Gymnasium's

The stand-ins (MinimalBox, MinimalDiscrete, always defined, for tests and for callers who want
them) follow Gymnasium 1.x: ``seed()`` returns the int seed used, ``sample(mask=None,
probability=None)``, ``contains`` casts like Gymnasium (a float64 array is not in a float32
Box), ``is_np_flattenable`` is True, and flattening maps a Discrete to a one-hot vector.
"""
from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np

__all__ = ["Box", "Discrete", "Space", "flatdim", "flatten", "unflatten", "flatten_space", "GYMNASIUM",
           "MinimalSpace", "MinimalBox", "MinimalDiscrete"]


def _seed_generator(seed: Optional[int]) -> "tuple[np.random.Generator, int]":
    """A Generator and the int seed it came from (a fresh random one when seed is None), as
    gymnasium.utils.seeding.np_random does."""
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
        raise ValueError("seed must be a non-negative int or None, not %r" % (seed,))
    if seed is None:
        seed = int(np.random.SeedSequence().entropy)  # type: ignore[arg-type]  # an int when not given
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(int(seed)))), int(seed)


class MinimalSpace:
    """The base of the stand-ins: shape, dtype, a lazily seeded np_random, seed(), contains()."""

    def __init__(self, shape: Optional[Sequence[int]] = None, dtype: Any = None, seed: Optional[int] = None):
        self._shape = None if shape is None else tuple(int(n) for n in shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._np_random: Optional[np.random.Generator] = None
        if seed is not None:
            self.seed(seed)

    @property
    def shape(self) -> "tuple[int, ...]":
        """The shape of the space's elements."""
        assert self._shape is not None
        return self._shape

    @property
    def np_random(self) -> np.random.Generator:
        """The generator sample() draws from (seeded randomly on first use, as Gymnasium)."""
        if self._np_random is None:
            self.seed()
        assert self._np_random is not None
        return self._np_random

    def seed(self, seed: Optional[int] = None) -> int:
        """Seed sample()'s generator; returns the seed used (a random one for None)."""
        self._np_random, used = _seed_generator(seed)
        return used

    def contains(self, x: Any) -> bool:  # pragma: no cover - overridden
        """Whether x is an element of the space."""
        raise NotImplementedError

    def __contains__(self, x: Any) -> bool:
        return self.contains(x)

    @property
    def is_np_flattenable(self) -> bool:
        """True: flatten() maps every element to a 1-D array."""
        return True


class MinimalBox(MinimalSpace):
    """A box in R^n, as gymnasium.spaces.Box(low, high, shape=None, dtype=np.float32, seed=None)."""

    def __init__(self, low: Any, high: Any, shape: Optional[Sequence[int]] = None, dtype: Any = np.float32,
                 seed: Optional[int] = None):
        dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.ndim(low) else np.shape(high)
        shape = tuple(int(n) for n in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=dtype), shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=dtype), shape).copy()
        if np.any(self.low > self.high):
            raise ValueError("Box: low > high somewhere")
        self.bounded_below = np.isfinite(self.low)
        self.bounded_above = np.isfinite(self.high)
        super().__init__(shape, dtype, seed)

    def is_bounded(self, manner: str = "both") -> bool:
        """Whether the box is bounded "below", "above" or on "both" sides along every axis."""
        below, above = bool(np.all(self.bounded_below)), bool(np.all(self.bounded_above))
        if manner == "both":
            return below and above
        if manner == "below":
            return below
        if manner == "above":
            return above
        raise ValueError("manner is not in {'below', 'above', 'both'}, actual value: %r" % (manner,))

    def sample(self, mask: None = None, probability: None = None) -> np.ndarray:
        """A random element: uniform on bounded axes, exponential from a one-sided bound,
        standard normal on unbounded ones (Gymnasium's rule). A Box takes no mask."""
        if mask is not None or probability is not None:
            raise ValueError("Box.sample cannot be provided a mask or probability, actual value: %r"
                             % (mask if mask is not None else probability,))
        r = self.np_random
        out = np.empty(self.shape, dtype=np.float64)
        both = self.bounded_below & self.bounded_above
        below = self.bounded_below & ~self.bounded_above
        above = ~self.bounded_below & self.bounded_above
        free = ~self.bounded_below & ~self.bounded_above
        out[free] = r.normal(size=free[free].shape)
        out[below] = r.exponential(size=below[below].shape) + self.low[below]
        out[above] = self.high[above] - r.exponential(size=above[above].shape)
        out[both] = r.uniform(self.low[both], self.high[both], size=both[both].shape)
        return out.astype(self.dtype)

    def contains(self, x: Any) -> bool:
        """Whether x has the box's shape, a dtype that casts to it and lies within the bounds."""
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape and np.all(x >= self.low)
                    and np.all(x <= self.high))

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, MinimalBox) and self.shape == other.shape and self.dtype == other.dtype
                and np.allclose(self.low, other.low) and np.allclose(self.high, other.high))

    def __repr__(self) -> str:
        lo = self.low.flat[0] if self.low.size and np.all(self.low == self.low.flat[0]) else self.low
        hi = self.high.flat[0] if self.high.size and np.all(self.high == self.high.flat[0]) else self.high
        return "Box(%s, %s, %s, %s)" % (lo, hi, self.shape, self.dtype)


class MinimalDiscrete(MinimalSpace):
    """{start, ..., start + n - 1}, as gymnasium.spaces.Discrete(n, seed=None, start=0)."""

    def __init__(self, n: int, seed: Optional[int] = None, start: int = 0):
        if int(n) <= 0:
            raise ValueError("Discrete: n must be positive, not %r" % (n,))
        self.n = np.int64(n)
        self.start = np.int64(start)
        super().__init__((), np.int64, seed)

    def sample(self, mask: Optional[np.ndarray] = None, probability: Optional[np.ndarray] = None) -> np.int64:
        """A random element; with mask (int8 [n], 1 = allowed) uniform over the allowed ones
        (start when none is), with probability (float [n], summing to 1) drawn from it."""
        r = self.np_random
        if mask is not None and probability is not None:
            raise ValueError("only one of mask or probability can be provided")
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (int(self.n),) or mask.dtype != np.int8 or not np.all((mask == 0) | (mask == 1)):
                raise ValueError("the mask must be an int8 array of shape (%d,) of 0s and 1s" % self.n)
            allowed = np.flatnonzero(mask)
            return self.start if allowed.size == 0 else np.int64(self.start + r.choice(allowed))
        if probability is not None:
            p = np.asarray(probability, dtype=np.float64)
            if p.shape != (int(self.n),) or np.any(p < 0) or not np.isclose(p.sum(), 1):
                raise ValueError("the probability must be a float array of shape (%d,) summing to 1" % self.n)
            return np.int64(self.start + r.choice(int(self.n), p=p))
        return np.int64(self.start + r.integers(int(self.n)))

    def contains(self, x: Any) -> bool:
        """Whether x is an integer (or a 0-d integer array) in {start, ..., start + n - 1}."""
        if isinstance(x, int):  # bool included, as Gymnasium
            v = x
        elif isinstance(x, (np.generic, np.ndarray)) and np.issubdtype(x.dtype, np.integer) and x.shape == ():
            v = int(x.item())
        else:
            return False
        return bool(self.start <= v < self.start + self.n)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, MinimalDiscrete) and self.n == other.n and self.start == other.start

    def __repr__(self) -> str:
        return "Discrete(%d)" % self.n if self.start == 0 else "Discrete(%d, start=%d)" % (self.n, self.start)


def _minimal_flatdim(space: MinimalSpace) -> int:
    if isinstance(space, MinimalDiscrete):
        return int(space.n)
    if isinstance(space, MinimalBox):
        return int(np.prod(space.shape))
    raise NotImplementedError("flatdim: unknown space %r" % (space,))


def _minimal_flatten(space: MinimalSpace, x: Any) -> np.ndarray:
    if isinstance(space, MinimalDiscrete):
        onehot = np.zeros(int(space.n), dtype=space.dtype)
        onehot[int(x) - int(space.start)] = 1
        return onehot
    if isinstance(space, MinimalBox):
        return np.asarray(x, dtype=space.dtype).flatten()
    raise NotImplementedError("flatten: unknown space %r" % (space,))


def _minimal_unflatten(space: MinimalSpace, x: Any) -> Any:
    if isinstance(space, MinimalDiscrete):
        nonzero = np.nonzero(x)[0]
        if nonzero.size != 1:
            raise ValueError("%s is not a one-hot vector of %r" % (x, space))
        return np.int64(space.start + nonzero[0])
    if isinstance(space, MinimalBox):
        return np.asarray(x, dtype=space.dtype).reshape(space.shape)
    raise NotImplementedError("unflatten: unknown space %r" % (space,))


def _minimal_flatten_space(space: MinimalSpace) -> MinimalBox:
    if isinstance(space, MinimalDiscrete):
        return MinimalBox(0, 1, (int(space.n),), dtype=space.dtype)
    if isinstance(space, MinimalBox):
        return MinimalBox(space.low.flatten(), space.high.flatten(), dtype=space.dtype)
    raise NotImplementedError("flatten_space: unknown space %r" % (space,))


try:
    import gymnasium.spaces as _gym_spaces  # an optional dependency (pyproject.toml: extra pettingzoo)
except ImportError:  # the binding works without Gymnasium
    _gym_spaces = None

GYMNASIUM: bool = _gym_spaces is not None
"""True when Box, Discrete, Space and the flattening functions are Gymnasium's."""

if _gym_spaces is not None:
    Space: Any = _gym_spaces.Space
    Box: Any = _gym_spaces.Box
    Discrete: Any = _gym_spaces.Discrete
    flatdim = _gym_spaces.flatdim
    flatten = _gym_spaces.flatten
    unflatten = _gym_spaces.unflatten
    flatten_space = _gym_spaces.flatten_space
else:
    Space = MinimalSpace
    Box = MinimalBox
    Discrete = MinimalDiscrete

    def flatdim(space: Any) -> int:
        """The length of flatten(space, x)."""
        return _minimal_flatdim(space)

    def flatten(space: Any, x: Any) -> np.ndarray:
        """x as a 1-D array (a Discrete element as a one-hot vector)."""
        return _minimal_flatten(space, x)

    def unflatten(space: Any, x: Any) -> Any:
        """The inverse of flatten."""
        return _minimal_unflatten(space, x)

    def flatten_space(space: Any) -> Any:
        """The Box that flatten maps the space's elements into."""
        return _minimal_flatten_space(space)
