# Writes the README's code block of one language from one section to a file, as it is.
#   cmake -DREADME=<README.md> -DSECTION=<title after "## "> -DLANG=<c|cpp> -DOUT=<file>
#         -P extract_readme_snippet.cmake
# The section must hold exactly one ```LANG block: a missing section or block is an error, so a
# README edit that drops or renames the snippet breaks the build rather than skipping the test.
foreach(var README SECTION LANG OUT)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "extract_readme_snippet.cmake: -D${var}=... is required")
  endif()
endforeach()

file(READ "${README}" text)
string(FIND "${text}" "\n## ${SECTION}\n" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${README} has no section \"## ${SECTION}\"")
endif()
math(EXPR at "${at} + 1")
string(SUBSTRING "${text}" ${at} -1 section)
# The section ends where the next "## " heading begins.
string(LENGTH "## ${SECTION}\n" head)
string(SUBSTRING "${section}" ${head} -1 body)
string(FIND "${body}" "\n## " next)
if(NOT next EQUAL -1)
  string(SUBSTRING "${body}" 0 ${next} body)
endif()

set(fence "```${LANG}\n")
string(FIND "${body}" "${fence}" open)
if(open EQUAL -1)
  message(FATAL_ERROR "section \"## ${SECTION}\" of ${README} has no ${fence} block")
endif()
string(LENGTH "${fence}" fence_length)
math(EXPR start "${open} + ${fence_length}")
string(SUBSTRING "${body}" ${start} -1 code)
string(FIND "${code}" "```" close)
if(close EQUAL -1)
  message(FATAL_ERROR "the ${fence} block of \"## ${SECTION}\" is not closed")
endif()
string(SUBSTRING "${code}" ${close} -1 after)
string(SUBSTRING "${code}" 0 ${close} code)
string(FIND "${after}" "${fence}" second)
if(NOT second EQUAL -1)
  message(FATAL_ERROR "section \"## ${SECTION}\" has more than one ${fence} block: which one runs is ambiguous")
endif()

file(WRITE "${OUT}" "${code}")
