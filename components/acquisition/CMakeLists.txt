# Acquisition: DDS-free logic (sources, text format) + the DDS node + a thin main.
add_library(magtensor_acquisition_logic acquisition.cpp)
target_include_directories(magtensor_acquisition_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(magtensor_acquisition_logic PUBLIC magtensor_scenario magtensor_core magtensor_refusals)

add_executable(magtensor-acquisition main.cpp acquisition_node.cpp)
target_link_libraries(magtensor-acquisition PRIVATE magtensor_acquisition_logic magtensor_dds)
