magtensor_add_gtest(magtensor-test-core
  SOURCES geometry_test.cpp dipole_test.cpp sensor_error_test.cpp ef_model_test.cpp metrics_test.cpp
  LIBS magtensor_core
  LABELS core)
magtensor_add_gtest(magtensor-test-simulator
  SOURCES simulator_test.cpp vehicle_simulator_test.cpp
  LIBS magtensor_scenario
  LABELS core)
