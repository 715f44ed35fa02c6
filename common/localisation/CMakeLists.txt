# Dipole localisation (METHOD §9, issue 5): background estimate, closed form, Ipopt refinement,
# the streaming Localiser and the accuracy figures of magtensor-eval. No DDS.
add_library(magtensor_localisation
  src/observation.cpp
  src/background.cpp
  src/closed_form.cpp
  src/refinement_problem.cpp
  src/refinement.cpp
  src/localiser.cpp
  src/localisation_metrics.cpp
)
target_include_directories(magtensor_localisation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(magtensor_localisation
  PUBLIC magtensor_core magtensor_scenario
  PRIVATE PkgConfig::IPOPT)
