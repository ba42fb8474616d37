"""The ecosystem's own packages (PettingZoo, Gymnasium, MPE2) come from ../shared/thirdparty
through PYTHONPATH (ctest sets it; DENER_THIRDPARTY_DIR overrides the path at configure time).
Without them these tests skip (exit 77, which ctest reports as skipped) with a message, except
under CI (CI set), where a missing package is a failure: CI must run them."""
import os

import pytest


def pytest_configure(config):
    missing = []
    for name in ("pettingzoo", "gymnasium", "mpe2", "cloudpickle"):
        try:
            __import__(name)
        except ImportError as e:
            missing.append("%s (%s)" % (name, e))
    if not missing:
        return
    message = ("conformance tests need " + ", ".join(missing) +
               ": PettingZoo, Gymnasium and MPE2 come from ../shared/thirdparty (PYTHONPATH), "
               "cloudpickle and pygame from Debian (scripts/install-deps.sh)")
    if os.environ.get("CI"):
        raise pytest.UsageError("CI must run the conformance tests, but " + message)
    pytest.exit(message, returncode=77)
