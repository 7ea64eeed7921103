# Included after project(repetita) in the host build that the mcu build runs for its host
# tools (CMAKE_PROJECT_repetita_INCLUDE, set by firmware/mcu/CMakeLists.txt). Defines the
# repetita-pil target at the end of the top-level directory unless the tree already did
# (tools/CMakeLists.txt adding tools/pil). include(), not add_subdirectory(): deferred
# calls may not create directories; tools/pil/CMakeLists.txt uses absolute paths for it.
function(_repetita_mcu_add_pil_tool)
  if(NOT TARGET repetita-pil)
    include(${CMAKE_SOURCE_DIR}/tools/pil/CMakeLists.txt)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _repetita_mcu_add_pil_tool)
