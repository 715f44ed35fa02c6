# Minimal subscribers an integrator starts from (idl/TOPICS.md): Fast DDS (C++, fastddsgen
# types) and Cyclone DDS (C, idlc types). Built with the suite; tests/interop runs both.
add_executable(magtensor-example-fastdds-subscriber fastdds_subscriber/main.cpp)
target_link_libraries(magtensor-example-fastdds-subscriber PRIVATE magtensor_idl)
add_executable(magtensor-example-cyclone-subscriber cyclone_subscriber/main.c)
target_link_libraries(magtensor-example-cyclone-subscriber PRIVATE magtensor_idl_cyclone)
set_target_properties(magtensor-example-cyclone-subscriber PROPERTIES C_STANDARD 11)
