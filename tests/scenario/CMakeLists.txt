# Scenario XML reader: the reference files parse to the numbers of METHOD §8, bad files are
# refused with file, line and element.
magtensor_add_gtest(magtensor-test-scenario
  SOURCES scenario_xml_test.cpp vehicle_xml_test.cpp
  LIBS magtensor_scenario
  LABELS scenario)
