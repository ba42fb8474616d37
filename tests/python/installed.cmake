# python.installed: install the libraries and the Python package into a fresh prefix, then
# import the package from there with no DENER_* variable set: it must find the installed
# libdener and libdener_render through its _install.py, and use them.
# Arguments: -DBUILD_DIR=... -DPREFIX=... -DPYTHON=... -DPYDIR=<DENER_INSTALL_PYTHONDIR>
file(REMOVE_RECURSE "${PREFIX}")
foreach(component runtime python)
  execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${PREFIX}" --component ${component}
    RESULT_VARIABLE rc OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake --install --component ${component} failed (${rc})")
  endif()
endforeach()
set(script [=[
import os, sys
import numpy as np
import dener
prefix = os.path.realpath(sys.argv[1])
lib = os.path.realpath(dener.library_path())
assert lib.startswith(prefix + os.sep), "libdener came from %s, not from %s" % (lib, prefix)
assert os.path.realpath(dener.__file__).startswith(prefix + os.sep), dener.__file__
w = dener.World(n_pursuers=2)
obs, rewards = w.step(np.zeros((w.n_agents, 2)))
img = dener.render_snapshot(w, width=32, height=32, margin=2)
assert img.shape == (32, 32, 3)
render = os.path.realpath(dener._lib.render_lib().path)
assert render.startswith(prefix + os.sep), render
print("installed package works: libdener %s from %s" % (dener.version(), lib))
]=])
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env --unset=DENER_LIBRARY --unset=DENER_RENDER_LIBRARY --unset=DENER_LIB_DIR
          "PYTHONPATH=${PREFIX}/${PYDIR}" PYTHONDONTWRITEBYTECODE=1
          ${PYTHON} -c "${script}" "${PREFIX}"
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the installed package failed (${rc})")
endif()
