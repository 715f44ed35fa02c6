# Dipole localisation (METHOD §9, issues 5 and 12): background estimate, closed form, the
# least-squares refinement (Ceres; Eigen LM and Ipopt for comparison), the streaming Localiser,
# the survey's target list and the accuracy figures of magtensor-eval. No DDS.
add_library(magtensor_localisation
  src/observation.cpp
  src/background.cpp
  src/closed_form.cpp
  src/refinement_problem.cpp
  src/refinement.cpp
  src/refinement_ceres.cpp
  src/refinement_eigen.cpp
  src/refinement_ipopt.cpp
  src/localiser.cpp
  src/targets.cpp
  src/pair_fit.cpp
  src/localisation_metrics.cpp
)
target_include_directories(magtensor_localisation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(magtensor_localisation
  PUBLIC magtensor_core magtensor_scenario
  PRIVATE PkgConfig::IPOPT Ceres::ceres)
