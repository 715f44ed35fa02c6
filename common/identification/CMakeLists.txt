# Identification of compensation parameters (issue 3, METHOD §5, §6). Pure math: no DDS, no I/O.
# Problem definitions (rows, bounds) live in src/problems/, the Ipopt calls in src/ipopt_*.cpp,
# the method registry in src/identify.cpp.
add_library(magtensor_identification
  src/identify.cpp
  src/input_checks.cpp
  src/rank.cpp
  src/linearised.cpp
  src/ipopt_least_squares.cpp
  src/ipopt_scalar_fit.cpp
  src/ipopt_quadratic.cpp
  src/genetic.cpp
  src/problems/bounds.cpp
  src/calibration_limits.cpp
  src/problems/seed_constraints.cpp
  src/problems/uniform_field.cpp
  src/problems/joint.cpp
  src/problems/sensor_level.cpp
  src/problems/reference_magnetometer.cpp
  src/problems/sensor_level_eddy.cpp
)
target_include_directories(magtensor_identification PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(magtensor_identification
  PUBLIC magtensor_scenario magtensor_core
  PRIVATE PkgConfig::IPOPT)
