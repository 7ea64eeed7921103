# repetita-model CLI: the model terms at one state as JSON (for people and other tools).
add_library(repetita_model_cli src/model_cli.cpp)
target_include_directories(repetita_model_cli PUBLIC include)
target_link_libraries(repetita_model_cli PUBLIC repetita::model nlohmann_json::nlohmann_json PRIVATE repetita_cli)
repetita_warnings(repetita_model_cli)

add_executable(repetita-model src/main.cpp)
target_link_libraries(repetita-model PRIVATE repetita_model_cli)
repetita_warnings(repetita-model)
