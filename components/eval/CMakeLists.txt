# magtensor-eval: the whole chain in one process, no DDS (core issue, identification issue).
add_library(magtensor_eval_report eval_report.cpp json_writer.cpp)
target_include_directories(magtensor_eval_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(magtensor_eval_report PUBLIC magtensor_evaluation)

add_executable(magtensor-eval main.cpp eval_options.cpp)
target_link_libraries(magtensor-eval PRIVATE magtensor_eval_report)
