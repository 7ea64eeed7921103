# The simulated robot as CAN nodes (three joint drives sharing the true plant):
# library repetita_robot_sim (transport-free, also used by the SIL codec-loopback mode)
# and the repetita-sim process on SocketCAN.
add_library(repetita_robot_sim src/robot_sim.cpp)
target_include_directories(repetita_robot_sim PUBLIC include)
target_link_libraries(repetita_robot_sim PUBLIC repetita_trace repetita_trajectory repetita_can_codec repetita_plant repetita_scenario)
repetita_warnings(repetita_robot_sim)

if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_executable(repetita-sim src/main.cpp)
  target_link_libraries(repetita-sim PRIVATE repetita_robot_sim repetita_socketcan repetita_cli nlohmann_json::nlohmann_json)
  repetita_warnings(repetita-sim)
endif()
