# Identification: DDS-free logic (Identifier) + the DDS node + a thin main.
add_library(magtensor_identification_logic identification.cpp)
target_include_directories(magtensor_identification_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(magtensor_identification_logic PUBLIC magtensor_identification magtensor_scenario magtensor_core)

add_executable(magtensor-identification main.cpp identification_node.cpp)
target_link_libraries(magtensor-identification PRIVATE magtensor_identification_logic magtensor_dds)
