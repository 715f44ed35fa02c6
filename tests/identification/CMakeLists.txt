# Identification (issue 3): noise-free recovery, rank properties, degenerate inputs.
magtensor_add_gtest(magtensor-test-identification
  SOURCES recovery_test.cpp rank_test.cpp degenerate_test.cpp genetic_test.cpp
          ipopt_options_file_test.cpp
  LIBS magtensor_identification
  LABELS identification)
# The accuracy table of issue 3 on the reference scenarios (needs the evaluation library).
if(TARGET magtensor_evaluation)
  magtensor_add_gtest(magtensor-test-identification-reference
    SOURCES reference_accuracy_test.cpp vehicle_test.cpp floor_test.cpp
    LIBS magtensor_evaluation
    LABELS identification)
endif()
