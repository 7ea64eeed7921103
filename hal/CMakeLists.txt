# HAL: interfaces the firmware core sees, and their implementations.
# The CAN codec builds everywhere; the SocketCAN transport only on Linux hosts.

# The interfaces only (header-only; no OS header): encoder, motor, tick source, CAN I/O.
add_library(repetita_hal_interfaces INTERFACE)
target_include_directories(repetita_hal_interfaces INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
add_subdirectory(can)
