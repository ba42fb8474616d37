"""dener.spaces' stand-ins (used when Gymnasium is not importable; always importable as
MinimalBox / MinimalDiscrete): Gymnasium's methods and return types. tests/python/conformance
compares them with Gymnasium's own classes call for call."""
import pickle

import numpy as np
import pytest

from dener import spaces
from dener.spaces import MinimalBox, MinimalDiscrete


def test_box_seed_sample_contains():
    box = MinimalBox(-1.0, 1.0, (3,), dtype=np.float64)
    assert box.seed(7) == 7 and isinstance(box.seed(7), int)
    first = box.sample()
    assert box.seed(7) == 7
    np.testing.assert_array_equal(box.sample(), first)  # the same seed, the same samples
    assert first.dtype == np.float64 and first.shape == (3,) and box.contains(first) and first in box
    assert isinstance(box.seed(), int)  # a random seed, returned
    assert not box.contains(np.array([2.0, 0.0, 0.0]))
    assert not box.contains(np.zeros(2))
    with pytest.raises(ValueError, match="mask"):
        box.sample(mask=np.ones(3))
    f32 = MinimalBox(-np.inf, np.inf, (2,), dtype=np.float32)
    assert f32.contains(np.zeros(2, dtype=np.float32)) and not f32.contains(np.zeros(2))  # Gymnasium's cast rule
    assert np.all(np.isfinite(f32.sample())) and f32.sample().dtype == np.float32
    assert not f32.is_bounded() and box.is_bounded("both")
    with pytest.raises(ValueError):
        MinimalBox(1.0, -1.0, (2,))


def test_discrete_seed_sample_mask_contains():
    d = MinimalDiscrete(5)
    assert d.seed(3) == 3
    draws = {int(d.sample()) for _ in range(200)}
    assert draws == {0, 1, 2, 3, 4} and isinstance(d.sample(), np.int64)
    mask = np.array([0, 0, 1, 0, 1], dtype=np.int8)
    assert {int(d.sample(mask=mask)) for _ in range(100)} == {2, 4}
    assert d.sample(mask=np.zeros(5, dtype=np.int8)) == 0  # nothing allowed: start
    assert {int(d.sample(probability=np.array([0, 1.0, 0, 0, 0]))) for _ in range(20)} == {1}
    with pytest.raises(ValueError):
        d.sample(mask=np.ones(4, dtype=np.int8))
    assert d.contains(4) and d.contains(np.int64(0)) and d.contains(np.array(2))
    assert not d.contains(5) and not d.contains(1.0) and d.contains(True) and 2 in d  # bool is an int, as Gymnasium has it


def test_flattening():
    box, d = MinimalBox(0, 1, (2, 3)), MinimalDiscrete(4, start=1)
    assert box.is_np_flattenable and d.is_np_flattenable
    x = box.sample()
    assert spaces._minimal_flatdim(box) == 6 and spaces._minimal_flatdim(d) == 4
    np.testing.assert_array_equal(spaces._minimal_unflatten(box, spaces._minimal_flatten(box, x)), x)
    np.testing.assert_array_equal(spaces._minimal_flatten(d, 3), [0, 0, 1, 0])  # 3 - start
    assert spaces._minimal_unflatten(d, np.array([0, 0, 0, 1])) == 4
    flat = spaces._minimal_flatten_space(d)
    assert flat.shape == (4,) and flat.contains(spaces._minimal_flatten(d, 2))


def test_they_pickle_with_their_generator():
    box = MinimalBox(-1, 1, (2,), seed=11)
    copy = pickle.loads(pickle.dumps(box))
    assert copy == box
    np.testing.assert_array_equal(copy.sample(), box.sample())


def test_without_gymnasium_the_package_uses_them():
    try:
        import gymnasium  # noqa: F401
    except ImportError:
        assert not spaces.GYMNASIUM and spaces.Box is MinimalBox and spaces.Discrete is MinimalDiscrete
        assert spaces.flatdim(MinimalBox(0, 1, (3,))) == 3
    else:
        assert spaces.GYMNASIUM and spaces.Box is gymnasium.spaces.Box
