# repetita-dbcgen: docs/repetita.dbc is generated from the codec's signal table.
add_library(repetita_dbc_text STATIC dbc_text.cpp)
target_include_directories(repetita_dbc_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(repetita_dbc_text PUBLIC repetita_can_codec)
repetita_warnings(repetita_dbc_text)

add_executable(repetita-dbcgen dbcgen.cpp)
target_link_libraries(repetita-dbcgen PRIVATE repetita_dbc_text repetita_cli)
repetita_warnings(repetita-dbcgen)
