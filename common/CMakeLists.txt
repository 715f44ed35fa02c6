# Pure-math libraries: they know nothing of DDS. Dependency order:
#   core  <-  scenario  <-  identification, localisation  <-  evaluation
add_subdirectory(core)
add_subdirectory(scenario)
foreach(lib identification localisation evaluation)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
