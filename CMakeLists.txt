cmake_minimum_required(VERSION 3.22)
project(magtensor VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
add_compile_options(-Wall -Wextra -Wpedantic)
# libFuzzer + ASan/UBSan sub-build (clang only; tests/fuzz/run.sh makes it): the main build stays gcc.
option(MAGTENSOR_FUZZ "build the libFuzzer targets with ASan/UBSan (clang)" OFF)
if(MAGTENSOR_FUZZ)
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

# Debian 12 packages only (README lists them); nothing is fetched at build time.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tinyxml2 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(Ceres REQUIRED)  # localisation refinement (issue 12)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

# Source and data locations baked into tests and tools, so they run from any directory.
set(MAGTENSOR_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(common)
# IDL types are generated into the build tree (idl/CMakeLists.txt), used by components/ only.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/idl/CMakeLists.txt)
  add_subdirectory(idl)
endif()
add_subdirectory(components)
# Minimal subscribers for integrators (Fast DDS C++, Cyclone DDS C), run by tests/interop.
add_subdirectory(examples)

if(MAGTENSOR_FUZZ)
  add_subdirectory(tests/fuzz)
else()
  include(CTest)
  if(BUILD_TESTING)
    add_subdirectory(tests)
  endif()
endif()

# cmake --install: programs in <prefix>/bin, the shipped data (configs, QoS, scenarios, host
# manifests, systemd units) in <prefix>/share/magtensor, where the programs look for it
# (components/dds/include/magtensor/dds/paths.hpp). Configs name each other relatively
# (../qos/magtensor.xml), so the same files work in the source tree and installed.
include(GNUInstallDirs)
install(TARGETS magtensor-acquisition magtensor-compensation magtensor-identification
  magtensor-localisation magtensor-recorder magtensor-monitor magtensor-request magtensor-eval
  magtensor-launch magtensor-echo magtensor-record magtensor-replay
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# magtensor-report is a python3 script configured into the build's bin directory.
install(PROGRAMS ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/magtensor-report DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY deploy/config deploy/qos deploy/scenarios deploy/hosts deploy/systemd
  DESTINATION ${CMAKE_INSTALL_DATADIR}/magtensor)
