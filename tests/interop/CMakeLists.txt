# Interoperability with Eclipse Cyclone DDS 0.10 (Debian's cyclonedds-dev): a C program built
# from the suite's IDL with Cyclone's idlc, run against the real Fast DDS processes on loopback
# (interop_test.py). Generated code stays in the build tree.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_executable(magtensor-cyclone-peer cyclone_peer.c)
target_link_libraries(magtensor-cyclone-peer PRIVATE magtensor_idl_cyclone m)
set_target_properties(magtensor-cyclone-peer PROPERTIES C_STANDARD 11)

set(interop_cases
  cyclone_subscribes 201
  cyclone_publishes 202
  cyclone_requests 203
  examples 204)
while(interop_cases)
  list(POP_FRONT interop_cases name domain)
  add_test(NAME interop.${name}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/interop_test.py ${name}
      --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --source ${MAGTENSOR_SOURCE_DIR} --domain ${domain}
      --work ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set_tests_properties(interop.${name} PROPERTIES TIMEOUT 240 LABELS "interop;multiprocess")
endwhile()
