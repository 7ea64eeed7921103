# The fault-injection gateway between the controller's and the plant's CAN buses
# (tools/faults/run and the hil.gateway test drive it). Linux only: raw SocketCAN.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_executable(repetita-fault-gateway gateway.cpp)
  target_link_libraries(repetita-fault-gateway PRIVATE repetita_cli nlohmann_json::nlohmann_json)
  repetita_warnings(repetita-fault-gateway)
endif()
