# repetita_warnings(<target>): the project's warning set, as errors, on project code
# only (Eigen, KDL and other dependencies are SYSTEM includes).
option(REPETITA_WERROR "Treat project warnings as errors" ON)
function(repetita_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    $<$<BOOL:${REPETITA_WERROR}>:-Werror>)
endfunction()
