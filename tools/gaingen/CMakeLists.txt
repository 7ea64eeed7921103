# Gain-table generator: library (used by the CLI, the tests and the SIL runner), CLI,
# benchmark. Host only, double precision.
add_library(repetita_gaingen
  src/config.cpp
  src/riccati.cpp
  src/generate.cpp
  src/emit.cpp
)
add_library(repetita::gaingen ALIAS repetita_gaingen)
target_include_directories(repetita_gaingen PUBLIC include)
target_link_libraries(repetita_gaingen
  PUBLIC repetita::model repetita_firmware_headers Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json)
repetita_warnings(repetita_gaingen)

# The CLI and the benchmark follow once the robot model (repetita::model) is implemented.
