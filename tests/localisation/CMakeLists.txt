# Localisation estimators (issue 5): analytic cases, derivatives, refusals, reference scenario.
magtensor_add_gtest(magtensor-test-localisation
  SOURCES closed_form_test.cpp refinement_test.cpp background_test.cpp
  LIBS magtensor_localisation
  LABELS localisation)
magtensor_add_gtest(magtensor-test-localisation-reference
  SOURCES reference_scenario_test.cpp
  LIBS magtensor_localisation magtensor_evaluation magtensor_scenario
  LABELS localisation)
magtensor_add_gtest(magtensor-test-localisation-targets
  SOURCES targets_test.cpp
  LIBS magtensor_localisation magtensor_evaluation magtensor_scenario
  LABELS localisation)
if(TARGET magtensor_localisation_logic)
  magtensor_add_gtest(magtensor-test-localisation-component
    SOURCES component_test.cpp
    LIBS magtensor_localisation_logic magtensor_scenario
    LABELS localisation)
  # Output full scale of the estimates and the target list (issue 10), no DDS.
  magtensor_add_gtest(magtensor-test-localisation-output-check
    SOURCES output_check_test.cpp
    LIBS magtensor_localisation_logic
    LABELS localisation)
endif()

# The localisation process with the others on loopback, own DDS domain (70).
if(TARGET magtensor-localisation AND EXISTS ${MAGTENSOR_SOURCE_DIR}/components/tools/magtensor_launch.py)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  # One multi-process case: NAME run by SCRIPT in DOMAIN, working in a folder named after SCRIPT.
  function(localisation_mp_test name script domain timeout labels)
    get_filename_component(work ${script} NAME_WE)
    add_test(NAME localisation.${name}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${script}
        --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --source ${MAGTENSOR_SOURCE_DIR} --domain ${domain}
        --work ${CMAKE_CURRENT_BINARY_DIR}/${work})
    set_tests_properties(localisation.${name} PROPERTIES TIMEOUT ${timeout} LABELS "${labels}")
  endfunction()
  localisation_mp_test(multiprocess_estimates_over_dds mp_localisation.py 70 240 "localisation;multiprocess")
  # The target list over DDS on deploy/scenarios/targets.xml, own domain (71; issue 12).
  localisation_mp_test(multiprocess_target_list_over_dds mp_targets.py 71 400 "localisation;multiprocess")
  # Output full scale over DDS (issue 10): a localiser with range_m 60 on paper.xml, own domain
  # (63: ids <= 100 keep the RTPS ports below the ephemeral range, idl/TOPICS.md).
  localisation_mp_test(multiprocess_full_scale mp_full_scale.py 63 240 "localisation;multiprocess;security")
endif()

# Command-line and config errors are refused with a message naming the option (exit code 2).
if(TARGET magtensor-localisation)
  add_test(NAME localisation.cli_refuses_bad_window
    COMMAND magtensor-localisation --config ${MAGTENSOR_SOURCE_DIR}/deploy/config/localisation.xml --window-m 0)
  set_tests_properties(localisation.cli_refuses_bad_window PROPERTIES
    PASS_REGULAR_EXPRESSION "config_error error=\"--window-m must be a positive length in metres\"" LABELS localisation)
  add_test(NAME localisation.cli_refuses_unknown_option
    COMMAND magtensor-localisation --config ${MAGTENSOR_SOURCE_DIR}/deploy/config/localisation.xml --bogus 1)
  set_tests_properties(localisation.cli_refuses_unknown_option PROPERTIES
    PASS_REGULAR_EXPRESSION "unknown option '--bogus'" LABELS localisation)
  # A bad <full_scale> (issue 10): exit 2, naming file, line, element and attribute (no DDS).
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME localisation.config_refuses_bad_full_scale
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/config_errors.py
      --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --source ${MAGTENSOR_SOURCE_DIR}
      --work ${CMAKE_CURRENT_BINARY_DIR}/config_errors)
  set_tests_properties(localisation.config_refuses_bad_full_scale PROPERTIES TIMEOUT 120 LABELS "localisation;security")
endif()

# Google Benchmark of the estimators; the ctest entry is a smoke run only (does it run).
add_executable(magtensor-bench-localisation bench_localisation.cpp)
target_link_libraries(magtensor-bench-localisation PRIVATE magtensor_localisation benchmark::benchmark)
add_test(NAME bench.localisation_smoke COMMAND magtensor-bench-localisation --benchmark_min_time=0.01)
set_tests_properties(bench.localisation_smoke PROPERTIES LABELS "bench;localisation" TIMEOUT 120)

# magtensor-localisation's logic publishing every sample at 10 and 100 Hz (issue 12).
if(TARGET magtensor_localisation_logic)
  add_executable(magtensor-bench-localisation-process bench_process.cpp)
  target_link_libraries(magtensor-bench-localisation-process PRIVATE magtensor_localisation_logic
    magtensor_scenario benchmark::benchmark)
  target_compile_definitions(magtensor-bench-localisation-process PRIVATE MAGTENSOR_SOURCE_DIR="${MAGTENSOR_SOURCE_DIR}")
  add_test(NAME bench.localisation_process_smoke
    COMMAND magtensor-bench-localisation-process --benchmark_filter=BM_ProcessPerSample/10$ --benchmark_min_time=0.01)
  set_tests_properties(bench.localisation_process_smoke PROPERTIES LABELS "bench;localisation" TIMEOUT 300
    PASS_REGULAR_EXPRESSION "BM_ProcessPerSample/10 .*published=")
endif()
