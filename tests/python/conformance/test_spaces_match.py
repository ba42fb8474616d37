"""dener.spaces' stand-ins behave as Gymnasium's own spaces, call for call: the same return
types and values of seed, contains and flattening, samples in the space, masks honoured."""
import gymnasium
import numpy as np
import pytest

from dener.spaces import MinimalBox, MinimalDiscrete

BOXES = [(-1.0, 1.0, (2,), np.float64), (-np.inf, np.inf, (5,), np.float32), (0.0, 1.0, (5,), np.float32)]


@pytest.mark.parametrize("low,high,shape,dtype", BOXES)
def test_box(low, high, shape, dtype):
    ours, theirs = MinimalBox(low, high, shape, dtype=dtype), gymnasium.spaces.Box(low, high, shape, dtype=dtype)
    assert type(ours.seed(5)) is type(theirs.seed(5)) and ours.seed(5) == theirs.seed(5)
    assert type(ours.seed()) is type(theirs.seed())
    for x in (ours.sample(), theirs.sample(), np.zeros(shape), np.zeros(shape, dtype=np.float32),
              np.full(shape, 2.0, dtype=dtype), np.zeros((1,) + shape, dtype=dtype), [0.5] * shape[0]):
        assert ours.contains(x) == theirs.contains(x), x
    s = ours.sample()
    assert s.dtype == theirs.sample().dtype and theirs.contains(s)
    assert ours.shape == theirs.shape and ours.dtype == theirs.dtype and ours.is_np_flattenable
    assert ours.is_bounded() == theirs.is_bounded()
    for bad in (dict(mask=np.ones(shape)), dict(probability=np.ones(shape))):
        with pytest.raises(Exception):
            theirs.sample(**bad)
        with pytest.raises(ValueError):
            ours.sample(**bad)
    from dener import spaces
    assert spaces._minimal_flatdim(ours) == gymnasium.spaces.flatdim(theirs)
    np.testing.assert_array_equal(spaces._minimal_flatten(ours, s), gymnasium.spaces.flatten(theirs, s))
    assert repr(ours) == repr(theirs)


def test_discrete():
    ours, theirs = MinimalDiscrete(5), gymnasium.spaces.Discrete(5)
    assert type(ours.seed(5)) is type(theirs.seed(5))
    assert type(ours.sample()) is type(theirs.sample())
    for x in (0, 4, 5, -1, np.int64(3), np.array(2), 1.0, True, np.array([1])):
        assert ours.contains(x) == theirs.contains(x), x
    mask = np.array([0, 1, 0, 0, 1], dtype=np.int8)
    assert {int(ours.sample(mask=mask)) for _ in range(50)} == {int(theirs.sample(mask=mask)) for _ in range(50)}
    assert ours.sample(mask=np.zeros(5, dtype=np.int8)) == theirs.sample(mask=np.zeros(5, dtype=np.int8))
    from dener import spaces
    assert spaces._minimal_flatdim(ours) == gymnasium.spaces.flatdim(theirs)
    np.testing.assert_array_equal(spaces._minimal_flatten(ours, 3), gymnasium.spaces.flatten(theirs, 3))
    assert spaces._minimal_unflatten(ours, np.eye(5)[2]) == gymnasium.spaces.unflatten(theirs, np.eye(5)[2])
    assert repr(ours) == repr(theirs)
