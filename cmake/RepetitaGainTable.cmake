# repetita_add_gain_table(NAME <symbol> CONFIG <controller.toml>)
# repetita_add_gain_table(NAME <symbol> SYNTHETIC_JOINTS <n>)
#   the second form: a synthetic table of n joints (random finite values, 20000 steps
#   stored every 20), for the size and the tick cost of an arm no robot file has yet.
#
# Runs repetita-gaingen at build time on CONFIG and yields the static library
# `repetita_table_<NAME>` (alias `repetita::table::<NAME>`) defining
# `extern const repetita::fw::GainTable repetita::tables::<NAME>`, declared in
# `#include "repetita/tables/<NAME>.hpp"`. The generator's JSON report is written next to
# the generated source: ${CMAKE_CURRENT_BINARY_DIR}/<NAME>/<NAME>.json.
#
# The command depends on CONFIG, on the generator and (through a depfile the generator
# writes) on the robot file CONFIG names, so editing one TOML regenerates only its table.
# Cross builds (where the host generator is not built) set REPETITA_GAINGEN_EXECUTABLE
# to a host-built repetita-gaingen.
set(REPETITA_GAINGEN_EXECUTABLE "" CACHE FILEPATH
  "Prebuilt host repetita-gaingen (for cross builds); empty: use the project's target")

function(repetita_add_gain_table)
  cmake_parse_arguments(PARSE_ARGV 0 ARG "" "NAME;CONFIG;SYNTHETIC_JOINTS" "")
  if(NOT ARG_NAME OR (NOT ARG_CONFIG AND NOT ARG_SYNTHETIC_JOINTS))
    message(FATAL_ERROR "repetita_add_gain_table: NAME and CONFIG (or SYNTHETIC_JOINTS) are required")
  endif()
  if(NOT ARG_NAME MATCHES "^[A-Za-z_][A-Za-z0-9_]*$")
    message(FATAL_ERROR "repetita_add_gain_table: NAME '${ARG_NAME}' must be a C++ identifier")
  endif()
  if(ARG_CONFIG)
    get_filename_component(config "${ARG_CONFIG}" ABSOLUTE)
    if(NOT EXISTS "${config}")
      message(FATAL_ERROR "repetita_add_gain_table(${ARG_NAME}): CONFIG ${config} does not exist")
    endif()
  endif()

  if(REPETITA_GAINGEN_EXECUTABLE)
    set(generator "${REPETITA_GAINGEN_EXECUTABLE}")
    set(generator_dep "${REPETITA_GAINGEN_EXECUTABLE}")
  elseif(TARGET repetita-gaingen)
    set(generator "$<TARGET_FILE:repetita-gaingen>")
    set(generator_dep repetita-gaingen)
  else()
    message(FATAL_ERROR "repetita_add_gain_table: no repetita-gaingen target; set REPETITA_GAINGEN_EXECUTABLE")
  endif()

  set(dir "${CMAKE_CURRENT_BINARY_DIR}/${ARG_NAME}")
  set(src "${dir}/${ARG_NAME}.cpp")
  set(hdr "${dir}/include/repetita/tables/${ARG_NAME}.hpp")
  set(report "${dir}/${ARG_NAME}.json")
  set(depfile "${dir}/${ARG_NAME}.d")
  if(ARG_SYNTHETIC_JOINTS)
    set(report "")
    add_custom_command(
      OUTPUT "${src}" "${hdr}"
      COMMAND "${generator}" --synthetic-joints ${ARG_SYNTHETIC_JOINTS} --out "${src}" --header "${hdr}"
              --symbol "${ARG_NAME}"
      DEPENDS ${generator_dep}
      COMMENT "Generating synthetic ${ARG_SYNTHETIC_JOINTS}-joint gain table ${ARG_NAME}"
      VERBATIM)
  else()
    add_custom_command(
      OUTPUT "${src}" "${hdr}" "${report}"
      COMMAND "${generator}" --config "${config}" --out "${src}" --header "${hdr}"
              --symbol "${ARG_NAME}" --report "${report}" --depfile "${depfile}"
      DEPENDS "${config}" ${generator_dep}
      DEPFILE "${depfile}"
      COMMENT "Generating gain table ${ARG_NAME} from ${ARG_CONFIG}"
      VERBATIM)
  endif()

  add_library(repetita_table_${ARG_NAME} STATIC "${src}" "${hdr}")
  add_library(repetita::table::${ARG_NAME} ALIAS repetita_table_${ARG_NAME})
  target_include_directories(repetita_table_${ARG_NAME} PUBLIC "${dir}/include")
  target_link_libraries(repetita_table_${ARG_NAME} PUBLIC repetita_firmware_headers)
  set_target_properties(repetita_table_${ARG_NAME} PROPERTIES
    REPETITA_GAIN_TABLE_REPORT "${report}" REPETITA_GAIN_TABLE_CONFIG "${config}")
  repetita_warnings(repetita_table_${ARG_NAME})
endfunction()
