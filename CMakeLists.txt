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
  find_package(Catch2 2 REQUIRED)
  find_package(benchmark REQUIRED)
  enable_testing()
  include(Catch)
  add_subdirectory(host_sim)
  add_subdirectory(tools)
  add_subdirectory(gains)
  add_subdirectory(tests)
endif()
