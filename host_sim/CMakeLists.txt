# The robot model (used by tools/gaingen with nominal parameters and by the plant
# with true parameters) and the true-plant simulator.
add_library(repetita_model
  model/src/toml_fields.cpp
  model/src/robot.cpp
)
add_library(repetita::model ALIAS repetita_model)
target_include_directories(repetita_model PUBLIC model/include)
target_link_libraries(repetita_model PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus)
repetita_warnings(repetita_model)

# The true plant (repetita::sim): true parameters, motors, disturbance, measurement.
add_library(repetita_plant plant/src/plant.cpp)
add_library(repetita::plant ALIAS repetita_plant)
target_include_directories(repetita_plant PUBLIC plant/include)
target_link_libraries(repetita_plant PUBLIC repetita::model)
repetita_warnings(repetita_plant)
