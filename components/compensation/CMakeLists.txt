# Compensation: DDS-free logic (Compensator) + the DDS node + a thin main.
add_library(magtensor_compensation_logic compensation.cpp)
target_include_directories(magtensor_compensation_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(magtensor_compensation_logic PUBLIC magtensor_scenario magtensor_core magtensor_refusals)

add_executable(magtensor-compensation main.cpp compensation_node.cpp)
target_link_libraries(magtensor-compensation PRIVATE magtensor_compensation_logic magtensor_dds)
