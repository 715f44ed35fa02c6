# The topic tools (magtensor-echo, magtensor-record, magtensor-replay) with the real processes,
# one DDS domain per case (tools_test.py).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(tools_cases
  errors 60
  echo 61
  record_replay 62
  report 64
  wait_readers 65)
while(tools_cases)
  list(POP_FRONT tools_cases name domain)
  add_test(NAME tools.${name}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools_test.py ${name}
      --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --source ${MAGTENSOR_SOURCE_DIR} --domain ${domain}
      --work ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set_tests_properties(tools.${name} PROPERTIES TIMEOUT 300 LABELS "tools;multiprocess")
endwhile()

magtensor_add_gtest(magtensor-test-topic-json SOURCES topic_json_test.cpp LIBS magtensor_topic_tools LABELS tools)
