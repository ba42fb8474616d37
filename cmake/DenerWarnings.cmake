# dener_warnings(target): the project's warning set; -Werror when DENER_WERROR is on (CI).
function(dener_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    $<$<BOOL:${DENER_WERROR}>:-Werror>)
endfunction()
