# ctest script: libdener's dynamic symbol table holds only the C ABI.
#   cmake -DLIBRARY=<libdener.so> -DNM=<nm> [-DHEADER=<dener.h>] [-DMIN_SYMBOLS=25] -P check_exports.cmake
# Fails if a defined dynamic symbol is neither dener_* nor the version node DENER_1, if fewer
# than MIN_SYMBOLS dener_* symbols are defined (so it cannot pass vacuously), or if a function
# that dener.h declares with DENER_API is not exported.
cmake_minimum_required(VERSION 3.22)

foreach(var LIBRARY NM)
  if(NOT ${var})
    message(FATAL_ERROR "check_exports.cmake: pass -D${var}=...")
  endif()
endforeach()
if(NOT MIN_SYMBOLS)
  set(MIN_SYMBOLS 25)
endif()
if(NOT EXISTS "${LIBRARY}")
  message(FATAL_ERROR "check_exports.cmake: ${LIBRARY} does not exist")
endif()

execute_process(
  COMMAND "${NM}" -D --defined-only "${LIBRARY}"
  OUTPUT_VARIABLE nm_out
  ERROR_VARIABLE nm_err
  RESULT_VARIABLE nm_rc)
if(NOT nm_rc EQUAL 0)
  message(FATAL_ERROR "${NM} -D --defined-only ${LIBRARY} failed (${nm_rc}): ${nm_err}")
endif()

string(REPLACE "\n" ";" lines "${nm_out}")
set(exported "")
set(offending "")
foreach(line IN LISTS lines)
  string(STRIP "${line}" line)
  if(line STREQUAL "")
    continue()
  endif()
  # "<address> <type> <name>[@@VERSION]"; absolute symbols such as the version node may have
  # an address of zeros. The name is the last field.
  string(REGEX MATCH "[^ \t]+$" name "${line}")
  string(REGEX REPLACE "@.*$" "" base "${name}")
  if(base MATCHES "^dener_")
    list(APPEND exported "${base}")
  elseif(base STREQUAL "DENER_1")
    # the symbol version node of dener.map
  else()
    list(APPEND offending "${line}")
  endif()
endforeach()
list(REMOVE_DUPLICATES exported)
list(LENGTH exported n_exported)

set(failed FALSE)
if(offending)
  list(LENGTH offending n_offending)
  string(REPLACE ";" "\n  " pretty "${offending}")
  message(SEND_ERROR "${n_offending} exported symbol(s) outside the C ABI (only dener_* may leave libdener):\n  ${pretty}")
  set(failed TRUE)
endif()
if(n_exported LESS MIN_SYMBOLS)
  message(SEND_ERROR "only ${n_exported} dener_* symbols are exported, expected at least ${MIN_SYMBOLS}:\n${nm_out}")
  set(failed TRUE)
endif()

if(HEADER)
  file(STRINGS "${HEADER}" api_lines REGEX "^[ \t]*DENER_API[ \t]")
  set(declared "")
  foreach(line IN LISTS api_lines)
    if(line MATCHES "(dener_[A-Za-z0-9_]+)[ \t]*\\(")
      list(APPEND declared "${CMAKE_MATCH_1}")
    endif()
  endforeach()
  list(LENGTH declared n_declared)
  if(n_declared EQUAL 0)
    message(SEND_ERROR "found no DENER_API declarations in ${HEADER}")
    set(failed TRUE)
  endif()
  set(missing "")
  foreach(fn IN LISTS declared)
    if(NOT fn IN_LIST exported)
      list(APPEND missing "${fn}")
    endif()
  endforeach()
  if(missing)
    string(REPLACE ";" "\n  " pretty "${missing}")
    message(SEND_ERROR "declared in dener.h but not exported by ${LIBRARY}:\n  ${pretty}")
    set(failed TRUE)
  endif()
  message(STATUS "dener.h declares ${n_declared} functions")
endif()

if(failed)
  message(FATAL_ERROR "exported-symbol check failed")
endif()
message(STATUS "libdener exports ${n_exported} dener_* symbols and nothing else")
