# Localisation estimators (issue 5): analytic cases, derivatives, refusals, reference scenario.
magtensor_add_gtest(magtensor-test-localisation
  SOURCES closed_form_test.cpp refinement_test.cpp background_test.cpp
  LIBS magtensor_localisation
  LABELS localisation)
magtensor_add_gtest(magtensor-test-localisation-reference
  SOURCES reference_scenario_test.cpp
  LIBS magtensor_localisation magtensor_evaluation magtensor_scenario
  LABELS localisation)
if(TARGET magtensor_localisation_logic)
  magtensor_add_gtest(magtensor-test-localisation-component
    SOURCES component_test.cpp
    LIBS magtensor_localisation_logic magtensor_scenario
    LABELS localisation)
endif()
