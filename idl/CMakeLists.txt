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

# The same IDL for Eclipse Cyclone DDS (C, Cyclone's idlc), for the interop tests and the
# Cyclone example: what a foreign application builds. Generated into the build tree only.
# Cyclone DDS is part of the stack (deploy/setup.sh): required, so its tests never go missing.
find_package(CycloneDDS REQUIRED)
find_program(IDLC idlc REQUIRED)
set(cyc_out ${CMAKE_CURRENT_BINARY_DIR}/generated/cyclone)
set(cyc_sources)
foreach(name ${MAGTENSOR_IDL_NAMES})
  list(APPEND cyc_sources ${cyc_out}/${name}.c)
endforeach()
add_custom_command(
  OUTPUT ${cyc_sources}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cyc_out}
  COMMAND sh -c "for f in \"$@\"; do \"$0\" -I \"${CMAKE_CURRENT_SOURCE_DIR}\" -o \"${cyc_out}\" \"$f\" || exit 1; done"
          ${IDLC} ${idl_files}
  DEPENDS ${idl_files}
  COMMENT "idlc: generating Cyclone DDS C types from idl/*.idl"
  VERBATIM)
add_library(magtensor_idl_cyclone STATIC ${cyc_sources})
target_compile_options(magtensor_idl_cyclone PRIVATE -w)
target_include_directories(magtensor_idl_cyclone PUBLIC ${cyc_out})
target_link_libraries(magtensor_idl_cyclone PUBLIC CycloneDDS::ddsc)
set_target_properties(magtensor_idl_cyclone PROPERTIES C_STANDARD 11 POSITION_INDEPENDENT_CODE ON)
