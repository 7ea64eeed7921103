cmake_minimum_required(VERSION 3.25)
project(repetita VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RepetitaWarnings)
include(RepetitaGainTable)

option(REPETITA_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(REPETITA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# The joint counts the host tools are built for, read from their one definition
# (REPETITA_HOST_JOINT_COUNTS in arm.hpp): the core's library for the tools holds these
# counts' controllers, the other counts are built for the tests only (firmware/).
if(NOT CMAKE_CROSSCOMPILING)
  set(arm_hpp ${CMAKE_CURRENT_SOURCE_DIR}/host_sim/model/include/repetita/model/arm.hpp)
  file(STRINGS ${arm_hpp} counts_line REGEX "^#define REPETITA_HOST_JOINT_COUNTS\\(X\\)")
  string(REGEX MATCHALL "X\\(([1-7])\\)" counts "${counts_line}")
  string(REGEX REPLACE "X\\(([1-7])\\)" "\\1" REPETITA_FIRMWARE_ARM_COUNTS "${counts}")
  if(NOT REPETITA_FIRMWARE_ARM_COUNTS)
    message(FATAL_ERROR "${arm_hpp}: expected a line '#define REPETITA_HOST_JOINT_COUNTS(X) X(3) X(6)'")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${arm_hpp})
endif()

# The firmware core and the HAL interfaces build for the host and for the MCU.
add_subdirectory(firmware)
add_subdirectory(hal)

if(CMAKE_CROSSCOMPILING)
  enable_testing()  # QEMU runs the images under ctest (firmware/mcu)
  add_subdirectory(firmware/mcu)
endif()

if(NOT CMAKE_CROSSCOMPILING)
  find_package(tomlplusplus 3 REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(orocos_kdl REQUIRED)
  find_package(urdfdom REQUIRED)  # URDF chains (host_sim/model urdf_chain)
  find_package(Catch2 2 REQUIRED)
  find_package(benchmark REQUIRED)
  find_package(GSL REQUIRED)  # periodic cubic splines (host_sim/trajectory)
  enable_testing()
  include(Catch)
  add_subdirectory(host_sim)
  add_subdirectory(tools)
  add_subdirectory(gains)
  add_subdirectory(tests)
endif()
