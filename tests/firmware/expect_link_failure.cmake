# ctest script: build TARGET in BUILD_DIR and PASS only if it fails at the LINK step
# with an undefined reference to a __wrap_ symbol (the heap guard), not for any other
# reason (a compile error would otherwise look like success).
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${TARGET}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "${TARGET} linked although it uses the heap: the link guard is broken")
endif()
if(NOT all MATCHES "undefined reference to `__wrap_")
  message(FATAL_ERROR "${TARGET} failed, but not on the heap guard:\n${all}")
endif()
string(REGEX MATCH "undefined reference to `__wrap_[A-Za-z0-9_]+'" hit "${all}")
message(STATUS "link guard rejected ${TARGET} as expected: ${hit}")
