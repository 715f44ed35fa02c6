# Deployment: host manifests, heartbeat tracking, systemd units (no DDS traffic), and the
# multi-host tests (three network namespaces on a bridge, as root; skipped with a message
# where namespaces cannot be made: exit code 77).
magtensor_add_gtest(deployment_test SOURCES deployment_test.cpp
  LIBS magtensor_launch_logic magtensor_dds LABELS deployment)
add_dependencies(deployment_test magtensor-launch magtensor-acquisition magtensor-compensation
  magtensor-identification magtensor-localisation magtensor-recorder magtensor-monitor)

find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(name pipeline_multicast pipeline_unicast pipeline_discovery_server kill_compensator
             monitor_names_dead_host link_cut late_host_calibration cut_during_manoeuvre identifier_swap)
  add_test(NAME multihost.${name}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/netns_harness.py ${name}
      --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --source ${MAGTENSOR_SOURCE_DIR}
      --work ${CMAKE_CURRENT_BINARY_DIR}/${name})
  # RUN_SERIAL: three real-time hosts load the machine; timing tests beside them would suffer.
  set_tests_properties(multihost.${name} PROPERTIES TIMEOUT 300 LABELS "multihost" SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endforeach()

# cmake --install into a scratch prefix; the installed programs find their files there.
add_test(NAME deployment.install
  COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSOURCE=${MAGTENSOR_SOURCE_DIR} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install-prefix
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_install.cmake)
set_tests_properties(deployment.install PROPERTIES TIMEOUT 120 LABELS deployment)
