# Scenario description, its XML reader (tinyxml2) and the forward-model simulator.
add_library(magtensor_scenario
  src/scenario.cpp
  src/scenario_xml.cpp
  src/simulator.cpp
  src/trajectory.cpp
)
target_include_directories(magtensor_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(magtensor_scenario PUBLIC magtensor_core PRIVATE tinyxml2::tinyxml2)
