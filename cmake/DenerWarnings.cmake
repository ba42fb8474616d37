# dener_warnings(target): the project's warning set; -Werror when DENER_WERROR is on (CI).
function(dener_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    # GCC 12 reports false positives inside Eigen's AVX-512 kernels (-Wmaybe-uninitialized) and
    # on std::string concatenation at -O3 (-Wrestrict, GCC bug 105329).
    $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>
    # ... and, under the sanitizers, -Wuninitialized in the same kernels.
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<BOOL:${DENER_SANITIZE}>>:-Wno-uninitialized>
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,14>>:-Wno-restrict>
    $<$<BOOL:${DENER_WERROR}>:-Werror>)
endfunction()
