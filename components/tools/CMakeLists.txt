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
