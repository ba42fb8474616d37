"""Shared fixtures of the binding's tests. The libraries come from $DENER_LIBRARY and
$DENER_RENDER_LIBRARY (ctest sets them to the build's); the package from $PYTHONPATH."""
import json
import os
import pathlib

import pytest

import dener
from dener import _lib

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]
DATA_DIR = SOURCE_DIR / "tests" / "data"


@pytest.fixture(scope="session")
def raw():
    """libdener's ctypes functions, for checking the wrapper against the C ABI called directly."""
    return _lib.dener_lib()


@pytest.fixture(scope="session")
def mpe_reference():
    with open(DATA_DIR / "mpe_physics.json") as f:
        return json.load(f)


@pytest.fixture(scope="session")
def render_lib():
    """libdener_render; under ctest it is always given, so a missing one is a failure there."""
    if not os.environ.get("DENER_RENDER_LIBRARY") and not dener.render.available():
        pytest.skip("libdener_render not found (set DENER_RENDER_LIBRARY)")
    return _lib.render_lib()
