# Tools around the DDS suite: magtensor-recorder (records, verifies and scores what crossed DDS).
find_package(nlohmann_json 3 REQUIRED)
add_library(magtensor_recorder_logic recorder.cpp)
target_include_directories(magtensor_recorder_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(magtensor_recorder_logic PUBLIC magtensor_scenario magtensor_core)

add_executable(magtensor-recorder recorder_main.cpp)
target_link_libraries(magtensor-recorder PRIVATE magtensor_recorder_logic magtensor_evaluation magtensor_dds
                      nlohmann_json::nlohmann_json)

# magtensor-monitor (status topic, liveliness) and magtensor-request (calibration requests).
add_executable(magtensor-monitor monitor_main.cpp)
target_link_libraries(magtensor-monitor PRIVATE magtensor_dds)
add_executable(magtensor-request request_main.cpp)
target_link_libraries(magtensor-request PRIVATE magtensor_dds)

# Topic tools: magtensor-echo, magtensor-record, magtensor-replay (JSON form of every topic,
# nlohmann-json; recording format in RECORDING.md).
add_library(magtensor_topic_tools topic_json.cpp recording.cpp tool_cli.cpp)
target_include_directories(magtensor_topic_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(magtensor_topic_tools PUBLIC magtensor_idl magtensor_safe_file nlohmann_json::nlohmann_json)
target_compile_definitions(magtensor_topic_tools PRIVATE MAGTENSOR_SOURCE_DIR="${MAGTENSOR_SOURCE_DIR}")
foreach(tool echo record replay)
  add_executable(magtensor-${tool} ${tool}_main.cpp)
  target_link_libraries(magtensor-${tool} PRIVATE magtensor_topic_tools magtensor_dds)
endforeach()

# magtensor-report (python3 + matplotlib): build/bin/magtensor-report runs with the first
# python3 that has matplotlib (Debian's python3-matplotlib is for /usr/bin/python3, which need
# not be the first python3 on PATH).
set(report_python "")
foreach(candidate /usr/bin/python3 python3)
  find_program(report_py_${candidate} NAMES ${candidate} NO_CACHE)
  if(report_py_${candidate} AND NOT report_python)
    execute_process(COMMAND ${report_py_${candidate}} -c "import matplotlib" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
    if(rc EQUAL 0)
      set(report_python ${report_py_${candidate}})
    endif()
  endif()
endforeach()
if(NOT report_python)
  message(FATAL_ERROR "magtensor-report needs python3 with matplotlib (Debian: python3-matplotlib)")
endif()
set(MAGTENSOR_REPORT_PYTHON ${report_python} CACHE INTERNAL "python3 with matplotlib for magtensor-report")
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/magtensor_report.py report_body)
string(REGEX REPLACE "^#![^\n]*" "#!${report_python}" report_body "${report_body}")
file(CONFIGURE OUTPUT ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/magtensor-report CONTENT "${report_body}" @ONLY)
file(CHMOD ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/magtensor-report PERMISSIONS
     OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/magtensor_report.py)
