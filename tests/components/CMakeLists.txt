# Component tests without DDS traffic, and the QoS-profile test.
magtensor_add_gtest(qos_profiles_test SOURCES qos_profiles_test.cpp
  LIBS magtensor_dds tinyxml2::tinyxml2 LABELS components qos)
magtensor_add_gtest(acquisition_logic_test SOURCES acquisition_test.cpp
  LIBS magtensor_acquisition_logic magtensor_scenario LABELS components)
magtensor_add_gtest(compensation_logic_test SOURCES compensation_test.cpp
  LIBS magtensor_compensation_logic LABELS components)
magtensor_add_gtest(identification_logic_test SOURCES identification_test.cpp
  LIBS magtensor_identification_logic magtensor_acquisition_logic LABELS components)
magtensor_add_gtest(middleware_test SOURCES middleware_test.cpp LIBS magtensor_dds LABELS components)
magtensor_add_gtest(realtime_test SOURCES realtime_test.cpp
  LIBS magtensor_dds magtensor_acquisition_logic magtensor_identification_logic magtensor_recorder_logic
  LABELS components)
