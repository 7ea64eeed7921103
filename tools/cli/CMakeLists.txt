# repetita_cli: what every command-line tool shares (header-only): finite-number
# validators, usage errors -> exit 2, the exit-status footer of --help, and atomic
# outputs (temporaries renamed only when the whole run succeeded, never onto an input).
# Used by repetita-ctrl (firmware/linux) too, so it depends on CLI11 and the standard
# library only (layer "cli", cmake/CheckLayers.cmake).
add_library(repetita_cli INTERFACE)
target_include_directories(repetita_cli INTERFACE ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(repetita_cli INTERFACE CLI11::CLI11)
