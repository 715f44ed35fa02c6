# Tools around the DDS suite: magtensor-recorder (records, verifies and scores what crossed DDS).
add_library(magtensor_recorder_logic recorder.cpp)
target_include_directories(magtensor_recorder_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(magtensor_recorder_logic PUBLIC magtensor_scenario magtensor_core)

add_executable(magtensor-recorder recorder_main.cpp)
target_link_libraries(magtensor-recorder PRIVATE magtensor_recorder_logic magtensor_evaluation magtensor_dds)

# magtensor-monitor (status topic, liveliness) and magtensor-request (calibration requests).
add_executable(magtensor-monitor monitor_main.cpp)
target_link_libraries(magtensor-monitor PRIVATE magtensor_dds)
add_executable(magtensor-request request_main.cpp)
target_link_libraries(magtensor-request PRIVATE magtensor_dds)

# Topic tools: magtensor-echo, magtensor-record, magtensor-replay (JSON form of every topic,
# nlohmann-json; recording format in RECORDING.md).
find_package(nlohmann_json 3 REQUIRED)
add_library(magtensor_topic_tools topic_json.cpp recording.cpp tool_cli.cpp)
target_include_directories(magtensor_topic_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(magtensor_topic_tools PUBLIC magtensor_idl nlohmann_json::nlohmann_json)
target_compile_definitions(magtensor_topic_tools PRIVATE MAGTENSOR_SOURCE_DIR="${MAGTENSOR_SOURCE_DIR}")
foreach(tool echo record replay)
  add_executable(magtensor-${tool} ${tool}_main.cpp)
  target_link_libraries(magtensor-${tool} PRIVATE magtensor_topic_tools magtensor_dds)
endforeach()
