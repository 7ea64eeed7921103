# The controller core: no heap, no OS, no exceptions; float32; same source for host and MCU.
add_library(repetita_firmware_headers INTERFACE)
target_include_directories(repetita_firmware_headers INTERFACE include)
target_link_libraries(repetita_firmware_headers INTERFACE repetita_hal_interfaces)

# repetita_firmware: the core (Controller, faults, table validation, loop glue).
# - EIGEN_NO_MALLOC: any Eigen heap allocation in the core asserts (debug builds);
#   the link guard in tests/firmware makes it a build-time guarantee.
# - EIGEN_DONT_VECTORIZE and -ffp-contract=off: host (SSE) and MCU (VFP with VFMA)
#   must evaluate the same float32 operations in the same order, so their commands
#   are bit-identical; no SIMD reductions, no fused multiply-add.
#   All three Eigen definitions are PRIVATE: the public headers use plain float
#   arrays, never Eigen types, so no Eigen code of the core is compiled in a caller's
#   translation unit, and callers (the SIL runner's plant, tools using dynamic Eigen)
#   are not forced into EIGEN_NO_MALLOC. The firmware tests add it themselves.
# - -fno-exceptions -fno-rtti: the MCU build has neither; the host build proves it.
# One object file per joint count (joints.hpp): an image links only the count it uses.
# The host builds every count 1..7 (the unit tests run them all); a cross build may list
# only the counts its images use (the mcu preset: 3 and 6), to save build time.
set(REPETITA_FIRMWARE_JOINT_COUNTS "1;2;3;4;5;6;7" CACHE STRING
  "joint counts the firmware library instantiates (each 1..7)")
set(REPETITA_FIRMWARE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/faults.cpp)
foreach(REPETITA_JOINTS IN LISTS REPETITA_FIRMWARE_JOINT_COUNTS)
  if(NOT REPETITA_JOINTS MATCHES "^[1-7]$")
    message(FATAL_ERROR "REPETITA_FIRMWARE_JOINT_COUNTS: expected counts 1..7, got '${REPETITA_JOINTS}'")
  endif()
  configure_file(src/controller_instance.cpp.in
    ${CMAKE_CURRENT_BINARY_DIR}/generated/controller_${REPETITA_JOINTS}.cpp @ONLY)
  list(APPEND REPETITA_FIRMWARE_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/generated/controller_${REPETITA_JOINTS}.cpp)
endforeach()
set(REPETITA_FIRMWARE_SOURCES ${REPETITA_FIRMWARE_SOURCES} CACHE INTERNAL "controller core sources")
set(REPETITA_FIRMWARE_PRIVATE_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/src CACHE INTERNAL
  "the core's private headers (law definitions)")
add_library(repetita_firmware STATIC ${REPETITA_FIRMWARE_SOURCES})
target_include_directories(repetita_firmware PRIVATE src)
target_link_libraries(repetita_firmware PUBLIC repetita_firmware_headers repetita_hal_interfaces
  PRIVATE Eigen3::Eigen)
target_compile_definitions(repetita_firmware PRIVATE EIGEN_NO_MALLOC EIGEN_DONT_VECTORIZE)
target_compile_options(repetita_firmware PRIVATE -ffp-contract=off -fno-exceptions -fno-rtti)
repetita_warnings(repetita_firmware)

# Host-only helpers (tests, benchmarks, SIL fixtures): synthetic in-memory tables.
if(NOT CMAKE_CROSSCOMPILING)
  add_library(repetita_firmware_testing INTERFACE)
  target_include_directories(repetita_firmware_testing INTERFACE testing/include)
  target_link_libraries(repetita_firmware_testing INTERFACE repetita_firmware_headers)
endif()

# REPETITA_FIRMWARE_SOURCES (above): the core's sources, for test executables that must
# compile them with extra checks (EIGEN_RUNTIME_NO_MALLOC and live asserts; tests/firmware).
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(linux)  # repetita-ctrl (Linux process)
endif()
