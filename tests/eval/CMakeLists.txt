# magtensor-eval as a user runs it: the JSON contract of the core issue and its errors.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME eval.json_none_and_truth
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_eval.py
          $<TARGET_FILE:magtensor-eval> ${MAGTENSOR_SOURCE_DIR}/deploy/scenarios/paper.xml)
set_tests_properties(eval.json_none_and_truth PROPERTIES LABELS eval TIMEOUT 300)

magtensor_add_gtest(magtensor-test-eval-options
  SOURCES eval_options_test.cpp ${MAGTENSOR_SOURCE_DIR}/components/eval/eval_options.cpp
  LIBS magtensor_eval_report
  LABELS eval)
target_include_directories(magtensor-test-eval-options PRIVATE ${MAGTENSOR_SOURCE_DIR}/components/eval)

# Issue 12: every magtensor-eval block the READMEs quote is what magtensor-eval prints.
add_test(NAME eval.readme_tables_match_output
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/readme_tables.py
          $<TARGET_FILE:magtensor-eval> ${MAGTENSOR_SOURCE_DIR}
          ${MAGTENSOR_SOURCE_DIR}/README.md ${MAGTENSOR_SOURCE_DIR}/common/localisation/README.md)
set_tests_properties(eval.readme_tables_match_output PROPERTIES LABELS eval TIMEOUT 900)

# Issue 13: the goals on the vehicle scenario (METHOD §10).
add_test(NAME eval.vehicle_goals
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_vehicle.py
          $<TARGET_FILE:magtensor-eval> ${MAGTENSOR_SOURCE_DIR}/deploy/scenarios/vehicle.xml
          ${MAGTENSOR_SOURCE_DIR}/README.md)
set_tests_properties(eval.vehicle_goals PROPERTIES LABELS eval TIMEOUT 900)

# Issue 13: the noise part of the floor is a lower bound for every method's residual (METHOD §10),
# over six seeds of every shipped scenario.
add_test(NAME eval.noise_floor_bounds_every_method
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_noise_bound.py
          $<TARGET_FILE:magtensor-eval>
          ${MAGTENSOR_SOURCE_DIR}/deploy/scenarios/paper.xml
          ${MAGTENSOR_SOURCE_DIR}/deploy/scenarios/equilateral.xml
          ${MAGTENSOR_SOURCE_DIR}/deploy/scenarios/survey.xml
          ${MAGTENSOR_SOURCE_DIR}/deploy/scenarios/targets.xml
          ${MAGTENSOR_SOURCE_DIR}/deploy/scenarios/vehicle.xml)
set_tests_properties(eval.noise_floor_bounds_every_method PROPERTIES LABELS eval TIMEOUT 600)

# Issue 13: the refined localisation's ratio and its attribution over other seeds and target
# positions of the vehicle scenario (METHOD §10); README quotes the output.
add_test(NAME eval.vehicle_localisation_spread
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_spread.py
          $<TARGET_FILE:magtensor-eval> ${MAGTENSOR_SOURCE_DIR}/deploy/scenarios/vehicle.xml
          ${MAGTENSOR_SOURCE_DIR}/README.md)
set_tests_properties(eval.vehicle_localisation_spread PROPERTIES LABELS eval TIMEOUT 900)

# Issue 13: sensor-level against the pass-noise floor and the Cramér–Rao floor with a 400- and a
# 4000-sample manoeuvre on the issue's 0.4 m / 0.02 nT configuration (METHOD §10).
add_test(NAME eval.manoeuvre_length
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/manoeuvre_length.py
          $<TARGET_FILE:magtensor-eval> ${MAGTENSOR_SOURCE_DIR}/deploy/scenarios/paper.xml
          ${MAGTENSOR_SOURCE_DIR}/README.md)
set_tests_properties(eval.manoeuvre_length PROPERTIES LABELS eval TIMEOUT 600)
