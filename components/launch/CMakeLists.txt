# magtensor-launch: host manifests, the supervisor and systemd units (deploy/hosts/FORMAT.md).
add_library(magtensor_launch_logic manifest.cpp supervisor.cpp systemd_units.cpp launch_main.cpp)
target_include_directories(magtensor_launch_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(magtensor_launch_logic PUBLIC magtensor_dds tinyxml2::tinyxml2)
add_executable(magtensor-launch main.cpp)
target_link_libraries(magtensor-launch PRIVATE magtensor_launch_logic)
