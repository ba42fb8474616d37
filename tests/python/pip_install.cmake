# python.pip_install: `pip install` the package into a fresh venv, offline, as the README says,
# then use it from there with only $DENER_LIBRARY set (the build's libdener).
#
#   python3 -m venv --system-site-packages --without-pip <venv>   (Debian's pip, setuptools, numpy)
#   <venv>/bin/python -m pip install --no-build-isolation --no-index <copy of bindings/python>
#
# Hermetic: no network (--no-index, no pip config: PIP_CONFIG_FILE=/dev/null), no cache, and
# nothing written into the source tree: pip builds in the project directory (build/,
# dener.egg-info/), so it is given a copy of bindings/python (pyproject.toml and dener/) in WORK.
# Arguments: -DSOURCE_DIR=... -DWORK=... -DPYTHON=... -DDENER_LIBRARY=...
cmake_minimum_required(VERSION 3.22)  # if(IN_LIST)
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/tmp")
set(src "${SOURCE_DIR}/bindings/python")
set(generated "${src}/build" "${src}/dener.egg-info")
set(before)
foreach(p IN LISTS generated)
  if(EXISTS "${p}")
    list(APPEND before "${p}")
  endif()
endforeach()

file(COPY "${src}/pyproject.toml" DESTINATION "${WORK}/project")
file(COPY "${src}/dener" DESTINATION "${WORK}/project"
  PATTERN "__pycache__" EXCLUDE PATTERN "*.pyc" EXCLUDE PATTERN "_install.py" EXCLUDE)

function(run what)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc})")
  endif()
endfunction()

set(venv "${WORK}/venv")
run("python3 -m venv" ${PYTHON} -m venv --system-site-packages --without-pip "${venv}")
set(env ${CMAKE_COMMAND} -E env --unset=PYTHONPATH --unset=DENER_LIBRARY --unset=DENER_RENDER_LIBRARY
        --unset=DENER_LIB_DIR --unset=PIP_INDEX_URL --unset=PIP_EXTRA_INDEX_URL --unset=PIP_FIND_LINKS
        PIP_CONFIG_FILE=/dev/null PIP_NO_CACHE_DIR=1 PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_INPUT=1
        "TMPDIR=${WORK}/tmp" PYTHONNOUSERSITE=1)
run("pip install" ${env} "${venv}/bin/python" -m pip install --no-build-isolation --no-index "${WORK}/project")
run("pip show dener" ${env} "${venv}/bin/python" -m pip show dener)

set(script [=[
import importlib.metadata as md
import os, sys
import numpy as np
import dener
venv = os.path.realpath(sys.argv[1])
where = os.path.realpath(dener.__file__)
assert where.startswith(venv + os.sep), "dener was imported from %s, not from the venv %s" % (where, venv)
assert not os.path.exists(os.path.join(os.path.dirname(where), "_install.py")), "pip installed _install.py"
assert os.path.isfile(os.path.join(os.path.dirname(where), "py.typed")), "py.typed is not installed"
assert md.version("dener") == dener.__version__, (md.version("dener"), dener.__version__)
dist = md.distribution("dener")
assert os.path.realpath(str(dist.locate_file("dener"))).startswith(venv + os.sep)
assert dist.read_text("INSTALLER").strip() == "pip"
assert dist.metadata["Requires-Python"] == ">=3.9" and "numpy" in dist.requires
assert dist.metadata.get_all("Provides-Extra") == ["pettingzoo"]
assert os.path.realpath(dener.library_path()) == os.path.realpath(os.environ["DENER_LIBRARY"])
w = dener.World(n_pursuers=3)
obs = w.reset(seed=1)
obs, rewards = w.step(np.zeros((w.n_agents, 2)))
assert obs.shape == (w.n_agents, w.obs_stride) and rewards.shape == (w.n_agents,) and w.info().steps == 1
print("pip-installed dener %s in %s works with libdener %s" % (md.version("dener"), venv, dener.version()))
]=])
run("the pip-installed package" ${env} "DENER_LIBRARY=${DENER_LIBRARY}" PYTHONDONTWRITEBYTECODE=1
    "${venv}/bin/python" -c "${script}" "${venv}")

foreach(p IN LISTS generated)
  if(EXISTS "${p}" AND NOT p IN_LIST before)
    message(FATAL_ERROR "the test wrote ${p} into the source tree")
  endif()
endforeach()
