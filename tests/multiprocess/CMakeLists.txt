# Multi-process tests: the real processes on loopback, one DDS domain per test so they may run
# in parallel; the harness waits on conditions with timeouts and cleans up children and
# Fast DDS shared-memory segments even on failure (mp_harness.py).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
# A plain Fast DDS writer with the default QoS (no deadline): the "foreign" application of
# the incompatible-QoS case.
add_executable(magtensor-test-foreign-writer foreign_writer.cpp)
target_link_libraries(magtensor-test-foreign-writer PRIVATE magtensor_idl)
set(mp_cases
  sequences_and_offline_equality 20
  late_compensator 21
  identifier_takeover 22
  replay_and_stream 23
  cli_and_config_errors 24
  liveliness_of_a_killed_component 25
  requests_drive_segments 26
  real_time_pacing 27
  frozen_tensor_reader 28
  fast_replay_slow_tensor_reader 29
  incompatible_foreign_writer 30
  deadline_when_paused 31
  vehicle_eddy_offline_equality 32)
while(mp_cases)
  list(POP_FRONT mp_cases name domain)
  add_test(NAME multiprocess.${name}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/mp_harness.py ${name}
      --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --source ${MAGTENSOR_SOURCE_DIR} --domain ${domain}
      --work ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set_tests_properties(multiprocess.${name} PROPERTIES TIMEOUT 180 LABELS multiprocess)
endwhile()
