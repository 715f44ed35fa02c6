# Documentation and data-file checks: every XML file well-formed for a strict parser (expat and
# libxml2's xmllint), and the QoS numbers idl/TOPICS.md promises equal the QoS file's.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(XMLLINT xmllint REQUIRED)
add_test(NAME docs.xml_well_formed
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_xml.py ${MAGTENSOR_SOURCE_DIR} ${XMLLINT})
set_tests_properties(docs.xml_well_formed PROPERTIES LABELS docs)
add_test(NAME docs.topics_qos_matches_qos_file
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_topics_qos.py ${MAGTENSOR_SOURCE_DIR})
set_tests_properties(docs.topics_qos_matches_qos_file PROPERTIES LABELS docs)
