# Geometry, sensor error model, E/F model, dipole forward model, metrics (METHOD §1-§4, §7).
add_library(magtensor_core
  src/geometry.cpp
  src/sensor_error.cpp
  src/ef_model.cpp
  src/dipole.cpp
  src/pose.cpp
  src/metrics.cpp
  src/calibration.cpp
  src/calibration_check.cpp
)
target_include_directories(magtensor_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(magtensor_core PUBLIC Eigen3::Eigen)
