# Executables. eval/ is the offline, DDS-free evaluator; the others are DDS processes built on
# the middleware layer in dds/.
foreach(dir eval dds acquisition compensation identification localisation tools launch)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
