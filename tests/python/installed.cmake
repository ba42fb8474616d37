# python.installed: install the libraries and the Python package into a fresh prefix, then
# import the package from there with no DENER_* variable set: it must find the installed
# libdener and libdener_render through its _install.py, and use them; importlib.metadata must
# find its dist-info, whose METADATA agrees with bindings/python/pyproject.toml.
#
# The package goes to <prefix>/<PYDIR>, PYDIR being the directory the build chose
# (bindings/python/CMakeLists.txt: the interpreter's site-packages layout for the configured
# prefix, e.g. lib/python3.11/dist-packages). A temporary prefix is on no interpreter's default
# sys.path, so that one directory is put on PYTHONPATH, as `site` would put it for a real prefix
# (test_sitedir.py checks that /usr/local and /usr get a directory on the default path).
# Arguments: -DBUILD_DIR=... -DPREFIX=... -DPYTHON=... -DPYDIR=... -DSOURCE_DIR=...
file(REMOVE_RECURSE "${PREFIX}")
function(install_component component)
  execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${PREFIX}" --component ${component}
    RESULT_VARIABLE rc OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake --install --component ${component} failed (${rc})")
  endif()
endfunction()
install_component(runtime)
install_component(python)

if(IS_ABSOLUTE "${PYDIR}")
  message(FATAL_ERROR "DENER_INSTALL_PYTHONDIR is absolute (${PYDIR}): a temporary prefix cannot be tested")
endif()
set(site "${PREFIX}/${PYDIR}")
# A dist-info an earlier cmake --install of another version left is removed by the next one
# (a pip-installed one, INSTALLER "pip", is not).
foreach(stale cmake pip)
  file(WRITE "${site}/dener-0.0.${stale}.dist-info/INSTALLER" "${stale}\n")
  file(WRITE "${site}/dener-0.0.${stale}.dist-info/METADATA" "Metadata-Version: 2.1\nName: dener\nVersion: 0.0\n")
endforeach()
install_component(python)
if(EXISTS "${site}/dener-0.0.cmake.dist-info" OR NOT EXISTS "${site}/dener-0.0.pip.dist-info")
  message(FATAL_ERROR "cmake --install did not remove its own stale dist-info only")
endif()
file(REMOVE_RECURSE "${site}/dener-0.0.pip.dist-info")

set(script [=[
import importlib.metadata as md
import os, sys
try:
    import tomllib  # Python 3.11
except ImportError:
    tomllib = None
import numpy as np
import dener
prefix, source = os.path.realpath(sys.argv[1]), sys.argv[2]
lib = os.path.realpath(dener.library_path())
assert lib.startswith(prefix + os.sep), "libdener came from %s, not from %s" % (lib, prefix)
pkg = os.path.realpath(dener.__file__)
assert pkg.startswith(prefix + os.sep), dener.__file__
assert os.path.isfile(os.path.join(os.path.dirname(pkg), "py.typed")), "py.typed is not installed"
w = dener.World(n_pursuers=2)
obs, rewards = w.step(np.zeros((w.n_agents, 2)))
img = dener.render_snapshot(w, width=32, height=32, margin=2)
assert img.shape == (32, 32, 3)
render = os.path.realpath(dener._lib.render_lib().path)
assert render.startswith(prefix + os.sep), render

# The dist-info: found, the installed copy's, and what pip would write from pyproject.toml.
assert md.version("dener") == dener.__version__, (md.version("dener"), dener.__version__)
dist = md.distribution("dener")
assert os.path.realpath(str(dist.locate_file("dener"))) == os.path.dirname(pkg), dist.locate_file("dener")
assert dist.read_text("INSTALLER") == "cmake\n"
meta = dist.metadata
assert meta["Name"] == "dener" and meta["Version"] == dener.__version__, dict(meta)
if tomllib is not None:
    with open(os.path.join(source, "bindings", "python", "pyproject.toml"), "rb") as f:
        project = tomllib.load(f)["project"]
    assert meta["Name"] == project["name"] and meta["Summary"] == project["description"], dict(meta)
    assert meta["Requires-Python"] == project["requires-python"], meta["Requires-Python"]
    extras = project["optional-dependencies"]
    assert meta.get_all("Provides-Extra") == list(extras), meta.get_all("Provides-Extra")
    expected = project["dependencies"] + ['%s ; extra == "%s"' % (r, e) for e, rs in extras.items() for r in rs]
    assert meta.get_all("Requires-Dist") == expected, (meta.get_all("Requires-Dist"), expected)
print("installed package works: dener %s, libdener %s from %s" % (md.version("dener"), dener.version(), lib))
]=])
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env --unset=DENER_LIBRARY --unset=DENER_RENDER_LIBRARY --unset=DENER_LIB_DIR
          "PYTHONPATH=${site}" PYTHONDONTWRITEBYTECODE=1 PYTHONNOUSERSITE=1
          ${PYTHON} -c "${script}" "${PREFIX}" "${SOURCE_DIR}"
  WORKING_DIRECTORY "${PREFIX}"
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the installed package failed (${rc})")
endif()
