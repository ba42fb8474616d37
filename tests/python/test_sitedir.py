"""cmake/dener_python_sitedir.py, which picks where `cmake --install` puts the package: for a
prefix the interpreter imports from, a directory on its default sys.path (so `import dener`
needs no PYTHONPATH), else sysconfig's posix_prefix purelib."""
import importlib.util
import json
import os
import subprocess
import sys
import sysconfig

import pytest

from conftest import SOURCE_DIR

SCRIPT = SOURCE_DIR / "cmake" / "dener_python_sitedir.py"
PY = "python%d.%d" % sys.version_info[:2]


def load():
    spec = importlib.util.spec_from_file_location("dener_python_sitedir", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run(prefix):
    """The script as CMake runs it: this interpreter, -E -s."""
    out = subprocess.run([sys.executable, "-E", "-s", str(SCRIPT), str(prefix)], capture_output=True, text=True,
                         check=True, timeout=60)
    return out.stdout.strip()


def default_path():
    out = subprocess.run([sys.executable, "-E", "-s", "-c", "import json, sys; print(json.dumps(sys.path))"],
                         capture_output=True, text=True, check=True, timeout=60)
    return [os.path.normpath(p) for p in json.loads(out.stdout) if p]


def test_a_prefix_on_the_default_path_gets_its_directory_there():
    path = default_path()
    checked = 0
    for prefix in ("/usr/local", "/usr", sys.prefix):
        rel = run(prefix)
        site = os.path.normpath(os.path.join(prefix, rel))
        if any(p.startswith(os.path.join(prefix, "lib")) and p.endswith("-packages") for p in path):
            assert site in path, (prefix, rel, path)
            checked += 1
    assert checked, "this interpreter imports from none of /usr/local, /usr, sys.prefix"


def test_debian_layout():
    # Debian's python3: /usr/local/lib/python3.X/dist-packages and /usr/lib/python3/dist-packages.
    path = default_path()
    if "/usr/lib/python3/dist-packages" not in path or sys.prefix != "/usr":
        pytest.skip("not Debian's /usr/bin/python3")
    assert run("/usr/local") == "lib/%s/dist-packages" % PY
    assert run("/usr") == "lib/python3/dist-packages"


def test_any_other_prefix_gets_the_posix_prefix_purelib(tmp_path):
    expected = os.path.relpath(sysconfig.get_path("purelib", "posix_prefix", vars={"base": str(tmp_path),
                                                                                   "platbase": str(tmp_path)}),
                               str(tmp_path))
    assert run(tmp_path) == expected == "lib/%s/site-packages" % PY


def test_choice_rules_on_given_paths():
    site_dir = load().site_dir
    debian = ["/usr/lib/python311.zip", "/usr/lib/python3.11", "/usr/lib/python3.11/lib-dynload",
              "/usr/local/lib/python3.11/dist-packages", "/usr/lib/python3/dist-packages",
              "/usr/lib/python3.11/dist-packages"]
    assert site_dir("/usr/local", debian) == "lib/python3.11/dist-packages"
    # /usr/local/... is under /usr too, but is not a site directory *of* /usr.
    assert site_dir("/usr", debian) == "lib/python3/dist-packages"
    assert site_dir("/usr/", debian) == "lib/python3/dist-packages"
    assert site_dir("/opt/venv", ["/opt/venv/lib/python3.11/site-packages"]) == "lib/python3.11/site-packages"
    assert site_dir("/", debian) == "lib/%s/site-packages" % PY  # the fallback
