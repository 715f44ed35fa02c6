# Google Benchmark targets (speed goals are benchmarks, never timed unit tests).
# magtensor-bench-identification: every identification method on the reference data (issue 3).
if(TARGET magtensor_evaluation)
  add_executable(magtensor-bench-identification bench_identification.cpp)
  target_link_libraries(magtensor-bench-identification PRIVATE magtensor_evaluation benchmark::benchmark)
  target_compile_definitions(magtensor-bench-identification PRIVATE MAGTENSOR_SOURCE_DIR="${MAGTENSOR_SOURCE_DIR}")
  # Smoke run only (does it start and finish); the timings themselves are read by people.
  add_test(NAME bench.identification_smoke
    COMMAND magtensor-bench-identification --benchmark_min_time=0.01)
  set_tests_properties(bench.identification_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()

# magtensor-bench-pipeline: the suite's acquisition -> compensation path against a bare Fast
# DDS writer -> relay -> reader, SHM and UDP loopback, 10 Hz .. the highest zero-loss rate
# (issue 8). A program people run (README "Real-time path benchmark"), not a timed test.
find_package(nlohmann_json 3 REQUIRED)
add_executable(magtensor-bench-pipeline bench_pipeline.cpp)
target_link_libraries(magtensor-bench-pipeline PRIVATE magtensor_idl nlohmann_json::nlohmann_json)
target_compile_definitions(magtensor-bench-pipeline PRIVATE MAGTENSOR_SOURCE_DIR="${MAGTENSOR_SOURCE_DIR}")

# magtensor-bench-eval-survey: magtensor-eval's work on 250, 2 500 and 25 000 samples (issue 12).
if(TARGET magtensor_evaluation)
  add_executable(magtensor-bench-eval-survey bench_eval_survey.cpp)
  target_link_libraries(magtensor-bench-eval-survey PRIVATE magtensor_evaluation benchmark::benchmark)
  target_compile_definitions(magtensor-bench-eval-survey PRIVATE MAGTENSOR_SOURCE_DIR="${MAGTENSOR_SOURCE_DIR}")
  # Smoke run on the shortest survey only; the 25 000-sample run is read by people (README).
  add_test(NAME bench.eval_survey_smoke
    COMMAND magtensor-bench-eval-survey --benchmark_filter=BM_EvalSurvey/250/)
  # It must have run (a filter that matches nothing also exits 0).
  set_tests_properties(bench.eval_survey_smoke PROPERTIES LABELS bench TIMEOUT 300
    PASS_REGULAR_EXPRESSION "BM_EvalSurvey/250/iterations:1 .*targets=1")
endif()

# A live magtensor-localisation publishing every sample of a 100 Hz survey in real time, over
# DDS, CPU from /proc (issue 12; localisation_live.py, README "Localisation speed"). The ctest
# entry is a short smoke run (it must have run and kept up); the README figure is the default
# 6 000-sample run. Own DDS domain 72.
if(TARGET magtensor-localisation)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME bench.localisation_live_smoke
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/localisation_live.py
      --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --source ${MAGTENSOR_SOURCE_DIR} --domain 72
      --work ${CMAKE_CURRENT_BINARY_DIR}/localisation_live --samples 500)
  set_tests_properties(bench.localisation_live_smoke PROPERTIES LABELS "bench;localisation;multiprocess" TIMEOUT 300
    PASS_REGULAR_EXPRESSION "magtensor-localisation live, 100 Hz, publishing every sample: [0-9]+ samples")
endif()

# Smoke run of magtensor-bench-pipeline (100 Hz only, no ladder, both transports): both paths
# deliver every sample and the probe's publication tap stamps them, so the program the README
# documents keeps working. Its figures are read by people (tests/bench/PIPELINE.md). Domain 73.
add_test(NAME bench.pipeline_smoke
  COMMAND magtensor-bench-pipeline --rates 100 --max-rates none --seconds 0.5 --domain 73
    --out ${CMAKE_CURRENT_BINARY_DIR}/pipeline_smoke.json)
set_tests_properties(bench.pipeline_smoke PROPERTIES LABELS "bench;multiprocess" TIMEOUT 300
  FAIL_REGULAR_EXPRESSION "tap missed"
  PASS_REGULAR_EXPRESSION "shm +sustained zero-loss rate: bare 100 Hz, suite 100 Hz.*udp +sustained zero-loss rate: bare 100 Hz, suite 100 Hz")
