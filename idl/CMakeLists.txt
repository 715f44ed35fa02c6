# DDS topic types: generated from the IDL files here with fastddsgen at build time, into the
# build tree only. One command generates every file (fastddsgen also regenerates the included
# common.idl for each file that includes it); it reruns whenever any IDL file changes.
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(MAGTENSOR_IDL_NAMES common sensor tensor calibration target status)
set(idl_out ${CMAKE_CURRENT_BINARY_DIR}/generated/magtensor_idl)
set(idl_files)
set(idl_sources)
set(idl_headers)
foreach(name ${MAGTENSOR_IDL_NAMES})
  list(APPEND idl_files ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  list(APPEND idl_sources ${idl_out}/${name}.cxx ${idl_out}/${name}PubSubTypes.cxx)
  list(APPEND idl_headers ${idl_out}/${name}.h ${idl_out}/${name}PubSubTypes.h)
endforeach()

add_custom_command(
  OUTPUT ${idl_sources} ${idl_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${idl_out}
  COMMAND ${FASTDDSGEN} -replace -d ${idl_out} -I ${CMAKE_CURRENT_SOURCE_DIR} ${idl_files}
  DEPENDS ${idl_files}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "fastddsgen: generating magtensor DDS types"
  VERBATIM)

add_library(magtensor_idl STATIC ${idl_sources} ${idl_headers})
# Generated code is not ours to lint.
target_compile_options(magtensor_idl PRIVATE -w)
set_target_properties(magtensor_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Consumers include "magtensor_idl/sensor.h" etc.
target_include_directories(magtensor_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated ${idl_out})
target_link_libraries(magtensor_idl PUBLIC fastcdr fastrtps)
