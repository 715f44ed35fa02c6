# Interoperability with Eclipse Cyclone DDS 0.10 (Debian's cyclonedds-dev): a C program built
# from the suite's IDL with Cyclone's idlc, run against the real Fast DDS processes on loopback
# (interop_test.py). Generated code stays in the build tree.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_executable(magtensor-cyclone-peer cyclone_peer.c)
target_link_libraries(magtensor-cyclone-peer PRIVATE magtensor_idl_cyclone m)
set_target_properties(magtensor-cyclone-peer PROPERTIES C_STANDARD 11)

# Domains below 101: their RTPS ports (7400 + 250*domain + ...) stay under Linux's ephemeral
# range (32768-60999). Cyclone DDS 0.10 also receives on its ephemeral transmit port and Fast DDS
# 2.9 neither sends nor checks the domain id in discovery, so a Cyclone process whose ephemeral
# port happened to be a discovery port of another running test's domain joined that domain too
# (seen in CI with 201/202: the identifier of one test identified on the other's raw samples).
# idl/TOPICS.md ("Domain ids") states the rule for integrators.
set(interop_cases
  cyclone_subscribes 91
  cyclone_publishes 92
  cyclone_requests 93
  examples 94)
while(interop_cases)
  list(POP_FRONT interop_cases name domain)
  add_test(NAME interop.${name}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/interop_test.py ${name}
      --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --source ${MAGTENSOR_SOURCE_DIR} --domain ${domain}
      --work ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set_tests_properties(interop.${name} PROPERTIES TIMEOUT 240 LABELS "interop;multiprocess")
endwhile()
