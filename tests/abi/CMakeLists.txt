# ABI stability: libdener and libdener_render against the baselines committed in abi/
# (abidw/abidiff from Debian's abigail-tools; tests/abi/abi.sh says what passes and fails).
#
# abidw reads types from DWARF, and the ci preset is Release without -g. Rather than run the
# check only in the RelWithDebInfo sanitizer build, the two shared libraries get -g in every
# build that has tests. It applies to their own translation units only (capi/src and
# frontends/render/src, where every exported function is defined; dener_core and everything
# else are untouched) and leaves the machine code as it is (GCC keeps code generation
# independent of -g; -fcompare-debug checks it). So the check runs in both CI builds, against
# one baseline: the dumps do not depend on the optimisation level or the sanitizers.
if(NOT CMAKE_BUILD_TYPE MATCHES "^(Debug|RelWithDebInfo)$")
  target_compile_options(dener PRIVATE -g)
  target_compile_options(dener_render PRIVATE -g)
endif()

find_program(DENER_ABIDW abidw)
find_program(DENER_ABIDIFF abidiff)
find_program(DENER_ABI_PYTHON3 NAMES python3)
# A missing tool is a failing test (abi.sh says to install abigail-tools), never a skipped one.
if(NOT DENER_ABIDW)
  set(DENER_ABIDW abidw)
endif()
if(NOT DENER_ABIDIFF)
  set(DENER_ABIDIFF abidiff)
endif()
if(NOT DENER_ABI_PYTHON3)
  set(DENER_ABI_PYTHON3 python3)
endif()
set(_dener_abi_env "ABIDW=${DENER_ABIDW}" "ABIDIFF=${DENER_ABIDIFF}" "PYTHON=${DENER_ABI_PYTHON3}")

set(_dener_abi_headers ${PROJECT_SOURCE_DIR}/capi/include/dener)
set(_dener_render_abi_headers ${PROJECT_SOURCE_DIR}/frontends/render/include/dener ${_dener_abi_headers})

add_test(NAME abi_compat_dener
  COMMAND ${CMAKE_COMMAND} -E env ${_dener_abi_env}
    sh ${CMAKE_CURRENT_SOURCE_DIR}/abi.sh check $<TARGET_FILE:dener> ${PROJECT_SOURCE_DIR}/abi/libdener.abi
      ${PROJECT_SOURCE_DIR}/abi/dener.abignore ${CMAKE_CURRENT_BINARY_DIR}/dener ${_dener_abi_headers})
add_test(NAME abi_compat_render
  COMMAND ${CMAKE_COMMAND} -E env ${_dener_abi_env}
    sh ${CMAKE_CURRENT_SOURCE_DIR}/abi.sh check $<TARGET_FILE:dener_render>
      ${PROJECT_SOURCE_DIR}/abi/libdener_render.abi ${PROJECT_SOURCE_DIR}/abi/dener.abignore
      ${CMAKE_CURRENT_BINARY_DIR}/render ${_dener_render_abi_headers})
set_tests_properties(abi_compat_dener abi_compat_render PROPERTIES LABELS abi TIMEOUT 120)
