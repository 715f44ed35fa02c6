# Component tests without DDS traffic, and the QoS-profile test.
magtensor_add_gtest(qos_profiles_test SOURCES qos_profiles_test.cpp
  LIBS magtensor_dds tinyxml2::tinyxml2 LABELS components qos)
