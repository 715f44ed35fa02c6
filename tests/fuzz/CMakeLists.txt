# libFuzzer targets (issue 10), built only in a clang sub-build with MAGTENSOR_FUZZ=ON:
#   CXX=clang++-14 cmake -S . -B build-fuzz -DMAGTENSOR_FUZZ=ON && cmake --build build-fuzz --target fuzz
# run.sh builds and runs them (short run in ctest, longer by hand; tests/fuzz/README.md).
set(fuzz_targets
  fuzz_scenario_xml magtensor_scenario
  fuzz_sample_line magtensor_acquisition_logic
  fuzz_calibration_check magtensor_core
  fuzz_config magtensor_dds
  fuzz_calibration_msg magtensor_dds)
add_custom_target(fuzz)
while(fuzz_targets)
  list(POP_FRONT fuzz_targets name lib)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${lib})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz ${name})
endwhile()
