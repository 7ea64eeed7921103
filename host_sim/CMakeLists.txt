# The robot model (used by tools/gaingen with nominal parameters and by the plant
# with true parameters) and the true-plant simulator.
add_library(repetita_model
  model/src/toml_fields.cpp
  model/src/robot.cpp
  model/src/chain.cpp
  model/src/urdf_chain.cpp
)
add_library(repetita::model ALIAS repetita_model)
target_include_directories(repetita_model PUBLIC model/include)
target_link_libraries(repetita_model PUBLIC repetita_hal_interfaces Eigen3::Eigen tomlplusplus::tomlplusplus PRIVATE urdfdom::urdfdom_model)
repetita_warnings(repetita_model)
# Eigen numerics at -O0 are 10-50x slower; in Debug (the ASan+UBSan preset) the tests
# use -O1 and the model and the plant, which every simulated second runs 40 000 times,
# -O2 (clang's -O1 leaves Eigen's evaluators out of line: the SIL tests took 1.4x as
# long, and -O2 compiles these files no slower here). Debug info, Eigen's asserts and
# the sanitizers stay.
set(REPETITA_DEBUG_O1 $<$<CONFIG:Debug>:-O1>)
set(REPETITA_DEBUG_O2 $<$<CONFIG:Debug>:-O2>)
target_compile_options(repetita_model PRIVATE ${REPETITA_DEBUG_O2})

# The true plant (repetita::sim): true parameters, motors, disturbance, measurement.
add_library(repetita_plant plant/src/plant.cpp)
add_library(repetita::plant ALIAS repetita_plant)
target_include_directories(repetita_plant PUBLIC plant/include)
target_link_libraries(repetita_plant PUBLIC repetita::model)
repetita_warnings(repetita_plant)
target_compile_options(repetita_plant PRIVATE ${REPETITA_DEBUG_O2})

# Scenarios (gains/sim*.toml): read by the SIL runner and the robot-sim process.
add_library(repetita_scenario scenario/src/scenario.cpp)
target_include_directories(repetita_scenario PUBLIC scenario/include)
target_link_libraries(repetita_scenario PUBLIC repetita::model repetita::plant)
repetita_warnings(repetita_scenario)
# The desired trajectory of a controller configuration ([trajectory]): the gain
# generator builds the table along it, the robot-sim measures the truth error against it.
# Every kind (cosine, Fourier, periodic spline, CSV) lives here and nowhere else.
add_library(repetita_trajectory trajectory/src/trajectory.cpp)
target_include_directories(repetita_trajectory PUBLIC trajectory/include)
target_link_libraries(repetita_trajectory PUBLIC repetita::model Eigen3::Eigen PRIVATE GSL::gsl)
repetita_warnings(repetita_trajectory)

# Trace rows, run summaries and their files (trace.csv, summary.json, ...): written by
# the SIL runner, repetita-sim and repetita-ctrl alike.
add_library(repetita_trace trace/src/trace.cpp)
target_include_directories(repetita_trace PUBLIC trace/include)
target_link_libraries(repetita_trace PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
repetita_warnings(repetita_trace)

add_subdirectory(robot_sim)
