# Localisation: DDS-free logic (TargetLocaliser) + the DDS node + a thin main (issue 5).
add_library(magtensor_localisation_logic localisation.cpp output_check.cpp)
target_include_directories(magtensor_localisation_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(magtensor_localisation_logic PUBLIC magtensor_localisation magtensor_core magtensor_refusals)

add_executable(magtensor-localisation main.cpp localisation_node.cpp)
target_link_libraries(magtensor-localisation PRIVATE magtensor_localisation_logic magtensor_dds)
