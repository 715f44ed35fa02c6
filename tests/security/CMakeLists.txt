# Issue 10: calibration checks, hardened inputs, DDS Security deployment mode.
magtensor_add_gtest(calibration_check_test SOURCES calibration_check_test.cpp
  LIBS magtensor_dds LABELS security)
magtensor_add_gtest(input_hardening_test SOURCES input_hardening_test.cpp
  LIBS magtensor_acquisition_logic magtensor_compensation_logic LABELS security)
add_executable(magtensor-test-inject inject_main.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(magtensor-test-inject PRIVATE magtensor_dds nlohmann_json::nlohmann_json)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(security_cases
  secured_pipeline 40
  calibration_attacks 42
  capture 44  # capture uses 44 and 45
  calibration_persisted 46
  bad_inputs 47
  output_files 48
  supervisor_shm 49
  status_identity 50
  refusal_episodes 51)
while(security_cases)
  list(POP_FRONT security_cases name domain)
  add_test(NAME security.${name}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/mp_security.py ${name}
      --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --source ${MAGTENSOR_SOURCE_DIR} --domain ${domain}
      --work ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set_tests_properties(security.${name} PROPERTIES TIMEOUT 400 LABELS "security;multiprocess")
endwhile()
magtensor_add_gtest(calibration_store_test SOURCES calibration_store_test.cpp LIBS magtensor_dds LABELS security)
magtensor_add_gtest(scenario_bounds_test SOURCES scenario_bounds_test.cpp LIBS magtensor_scenario LABELS security)
magtensor_add_gtest(eval_non_finite_test SOURCES eval_non_finite_test.cpp LIBS magtensor_eval_report LABELS security)
# libFuzzer short run (tests/fuzz/run.sh: clang sub-build with ASan/UBSan, kept crashes, 10 s each).
add_test(NAME fuzz.short_run COMMAND bash ${MAGTENSOR_SOURCE_DIR}/tests/fuzz/run.sh ${CMAKE_BINARY_DIR}/fuzz-build 10)
set_tests_properties(fuzz.short_run PROPERTIES TIMEOUT 1800 LABELS fuzz)
magtensor_add_gtest(bounded_buffers_test SOURCES bounded_buffers_test.cpp LIBS magtensor_identification_logic LABELS security)
magtensor_add_gtest(safe_file_test SOURCES safe_file_test.cpp LIBS magtensor_safe_file LABELS security)
