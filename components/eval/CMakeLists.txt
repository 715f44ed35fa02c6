# magtensor-eval: the whole chain in one process, no DDS (core issue, identification issue).
add_library(magtensor_eval_report eval_report.cpp json_writer.cpp)
target_include_directories(magtensor_eval_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(magtensor_eval_report PUBLIC magtensor_evaluation nlohmann_json::nlohmann_json)

add_executable(magtensor-eval main.cpp eval_options.cpp)
target_link_libraries(magtensor-eval PRIVATE magtensor_eval_report)
