# The controller core: no heap, no OS, no exceptions; float32; same source for host and MCU.
add_library(repetita_firmware_headers INTERFACE)
target_include_directories(repetita_firmware_headers INTERFACE include)
