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
# repetita_firmware holds the counts REPETITA_FIRMWARE_ARM_COUNTS (on the host the top-level
# CMakeLists.txt sets them to the host tools' REPETITA_HOST_JOINT_COUNTS: 3 and 6; by default
# every count); repetita_firmware_every_count adds the others, for the tests. tools/run
# builds only the tools, so only their counts.
set(REPETITA_FIRMWARE_JOINT_COUNTS "1;2;3;4;5;6;7" CACHE STRING
  "joint counts the firmware library instantiates (each 1..7)")
if(NOT DEFINED REPETITA_FIRMWARE_ARM_COUNTS)
  set(REPETITA_FIRMWARE_ARM_COUNTS ${REPETITA_FIRMWARE_JOINT_COUNTS})
endif()
set(REPETITA_FIRMWARE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/faults.cpp)
set(arm_count_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/faults.cpp)
set(other_count_sources "")
foreach(REPETITA_JOINTS IN LISTS REPETITA_FIRMWARE_JOINT_COUNTS)
  if(NOT REPETITA_JOINTS MATCHES "^[1-7]$")
    message(FATAL_ERROR "REPETITA_FIRMWARE_JOINT_COUNTS: expected counts 1..7, got '${REPETITA_JOINTS}'")
  endif()
  set(source ${CMAKE_CURRENT_BINARY_DIR}/generated/controller_${REPETITA_JOINTS}.cpp)
  configure_file(src/controller_instance.cpp.in ${source} @ONLY)
  list(APPEND REPETITA_FIRMWARE_SOURCES ${source})
  if(REPETITA_JOINTS IN_LIST REPETITA_FIRMWARE_ARM_COUNTS)
    list(APPEND arm_count_sources ${source})
  else()
    list(APPEND other_count_sources ${source})
  endif()
endforeach()
set(REPETITA_FIRMWARE_SOURCES ${REPETITA_FIRMWARE_SOURCES} CACHE INTERNAL "controller core sources")
set(REPETITA_FIRMWARE_PRIVATE_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/src CACHE INTERNAL
  "the core's private headers (law definitions)")
function(repetita_firmware_library name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PRIVATE src)
  target_link_libraries(${name} PUBLIC repetita_firmware_headers repetita_hal_interfaces
    PRIVATE Eigen3::Eigen)
  target_compile_definitions(${name} PRIVATE EIGEN_NO_MALLOC EIGEN_DONT_VECTORIZE)
  target_compile_options(${name} PRIVATE -ffp-contract=off -fno-exceptions -fno-rtti)
  repetita_warnings(${name})
endfunction()
repetita_firmware_library(repetita_firmware ${arm_count_sources})
if(other_count_sources)
  repetita_firmware_library(repetita_firmware_every_count ${other_count_sources})
  target_link_libraries(repetita_firmware_every_count PUBLIC repetita_firmware)
  set(REPETITA_FIRMWARE_LIBRARIES repetita_firmware repetita_firmware_every_count CACHE INTERNAL
    "the core's static libraries (tests/firmware checks their symbols)")
else()
  set(REPETITA_FIRMWARE_LIBRARIES repetita_firmware CACHE INTERNAL "the core's static libraries")
  add_library(repetita_firmware_every_count INTERFACE)
  target_link_libraries(repetita_firmware_every_count INTERFACE repetita_firmware)
endif()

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
