find_package(Threads REQUIRED)
# Safe output files (no symlink followed, atomic state files): DDS-free, so DDS-free tool
# libraries use it too (include/magtensor/dds/safe_file.hpp).
add_library(magtensor_safe_file src/safe_file.cpp)
target_include_directories(magtensor_safe_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Refusals counted always, logged once per episode (include/magtensor/dds/refusals.hpp): DDS-free,
# so the components' DDS-free logic libraries use it too.
add_library(magtensor_refusals src/refusals.cpp)
target_include_directories(magtensor_refusals PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Middleware layer: the one small DDS interface the components use (participant from a named
# profile, typed publishers/subscribers, status topic, signals, structured logs, config/CLI,
# core <-> IDL conversions).
add_library(magtensor_dds
  src/log.cpp
  src/shutdown.cpp
  src/participant.cpp
  src/events.cpp
  src/config.cpp
  src/status.cpp
  src/heartbeat.cpp
  src/paths.cpp
  src/convert.cpp
  src/calibration_intake.cpp
  src/calibration_store.cpp
  src/process.cpp
)
target_include_directories(magtensor_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(magtensor_dds PUBLIC magtensor_safe_file magtensor_refusals magtensor_idl magtensor_identification magtensor_scenario magtensor_core
  tinyxml2::tinyxml2 fastrtps fastcdr Threads::Threads)
include(GNUInstallDirs)
# Data files: installed under <prefix>/${CMAKE_INSTALL_DATADIR}/magtensor, found relative to
# the executable; a build tree falls back to the source tree's deploy/.
set_source_files_properties(src/paths.cpp PROPERTIES COMPILE_DEFINITIONS
  "MAGTENSOR_INSTALL_DATADIR=\"${CMAKE_INSTALL_DATADIR}\";MAGTENSOR_SOURCE_DEPLOY_DIR=\"${MAGTENSOR_SOURCE_DIR}/deploy\"")
