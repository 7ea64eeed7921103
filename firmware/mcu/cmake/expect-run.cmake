# cmake -DCOMMAND=<arg|arg|...> -DEXPECT_STATUS=<int> [-DEXPECT_OUTPUT=<regex>] -P expect-run.cmake
# Runs COMMAND and fails unless its exit status is EXPECT_STATUS exactly and (if given)
# its combined output matches EXPECT_OUTPUT. ctest alone can only tell zero from
# non-zero; this checks the status value that semihosting carried out of the image.
if(NOT DEFINED COMMAND OR NOT DEFINED EXPECT_STATUS)
  message(FATAL_ERROR "expect-run.cmake: COMMAND and EXPECT_STATUS are required")
endif()
string(REPLACE "|" ";" COMMAND "${COMMAND}")  # '|' separates the arguments
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err
  TIMEOUT 60)
set(all "${out}${err}")
message("${all}")
if(NOT "${status}" STREQUAL "${EXPECT_STATUS}")
  message(FATAL_ERROR "exit status ${status}, expected ${EXPECT_STATUS}")
endif()
if(DEFINED EXPECT_OUTPUT AND NOT all MATCHES "${EXPECT_OUTPUT}")
  message(FATAL_ERROR "output does not match: ${EXPECT_OUTPUT}")
endif()
message("exit status ${status} as expected")
