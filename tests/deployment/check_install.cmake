# cmake --install into PREFIX, then run the installed programs from an unrelated working
# directory: a config named without a path, the shipped manifests (relative paths inside),
# and the data directory must all come from PREFIX, not from the source or build tree.
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${PREFIX} RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()
foreach(f bin/magtensor-launch bin/magtensor-compensation bin/magtensor-acquisition bin/magtensor-eval
          share/magtensor/qos/magtensor.xml share/magtensor/config/compensation.xml
          share/magtensor/hosts/single-host.xml share/magtensor/hosts/three-host/mission.xml
          share/magtensor/scenarios/paper.xml share/magtensor/systemd/magtensor@.service)
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "not installed: ${PREFIX}/${f}")
  endif()
endforeach()
# Every user program the build makes is installed (tests, benchmarks, the interop test peer and
# the integrators' example subscribers stay in the build tree): a program added later without an
# install rule fails here.
file(GLOB built RELATIVE ${BUILD}/bin ${BUILD}/bin/magtensor-*)
foreach(p ${built})
  if(NOT p MATCHES "^magtensor-(test|bench|example)-|^magtensor-cyclone-peer$" AND NOT EXISTS ${PREFIX}/bin/${p})
    message(FATAL_ERROR "built but not installed: ${p} (add it to install(TARGETS ...) in CMakeLists.txt)")
  endif()
endforeach()
set(scratch ${PREFIX}/../install-cwd)
file(MAKE_DIRECTORY ${scratch})
# The launcher resolves a manifest by name under share/magtensor/hosts and checks it: every
# config, QoS file and program it names must be the installed ones.
execute_process(COMMAND ${PREFIX}/bin/magtensor-launch --print three-host/mission.xml
  WORKING_DIRECTORY ${scratch} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "installed magtensor-launch refused the installed manifest: ${err}")
endif()
file(REAL_PATH ${PREFIX} real_prefix)
foreach(expect "${real_prefix}/bin/magtensor-compensation" "--config ${real_prefix}/share/magtensor/config/compensation.xml"
               "--qos ${real_prefix}/share/magtensor/qos/magtensor.xml" "--host mission")
  string(FIND "${out}" "${expect}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "installed manifest's command lines lack '${expect}':\n${out}")
  endif()
endforeach()
foreach(tree "${BUILD}/bin/" "${SOURCE}/deploy/")
  string(FIND "${out}" "${tree}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "installed manifest refers to ${tree}:\n${out}")
  endif()
endforeach()
# A component given a config by name only reads the installed one, and that config's QoS file
# (../qos/magtensor.xml relative to it) is the installed one: the monitor on the loopback
# profile for a moment, in a domain no other test uses (99).
execute_process(COMMAND ${PREFIX}/bin/magtensor-monitor --config monitor.xml --domain 99
    --participant-profile magtensor_participant_loopback --duration-ms 200
  WORKING_DIRECTORY ${scratch} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err TIMEOUT 30)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "installed monitor with --config monitor.xml failed (${rc}): ${err}")
endif()
string(FIND "${err}" "event=qos_profiles_loaded file=${real_prefix}/share/magtensor/qos/magtensor.xml" at)
if(at EQUAL -1)
  message(FATAL_ERROR "installed monitor did not load the installed QoS file:\n${err}")
endif()
# The shipped systemd template is what the generator writes for an install in /usr/local and
# a manifest at /etc/magtensor/host.xml (kept in step by this test).
execute_process(COMMAND ${PREFIX}/bin/magtensor-launch --systemd ${PREFIX}/../units three-host/mission.xml
  WORKING_DIRECTORY ${scratch} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "magtensor-launch --systemd failed: ${err}")
endif()
foreach(f magtensor@.service magtensor.target magtensor@compensation.service.d/10-manifest.conf
          magtensor@identification.service.d/10-manifest.conf)
  if(NOT EXISTS ${PREFIX}/../units/${f})
    message(FATAL_ERROR "magtensor-launch --systemd wrote no ${f}")
  endif()
endforeach()
file(READ ${PREFIX}/../units/magtensor@.service unit)
string(FIND "${unit}" "ExecStart=${real_prefix}/bin/magtensor-launch --exec %i ${real_prefix}/share/magtensor/hosts/three-host/mission.xml" at)
if(at EQUAL -1)
  message(FATAL_ERROR "generated unit does not run the installed launcher on the manifest:\n${unit}")
endif()
# The shipped example unit (deploy/systemd/) is the generator's output for the mission host
# with the launcher in /usr/local/bin and the manifest in /etc/magtensor/host.xml.
string(REPLACE "${real_prefix}/bin/magtensor-launch" "/usr/local/bin/magtensor-launch" unit "${unit}")
string(REPLACE "${real_prefix}/share/magtensor/hosts/three-host/mission.xml" "/etc/magtensor/host.xml" unit "${unit}")
file(READ ${PREFIX}/share/magtensor/systemd/magtensor@.service shipped)
if(NOT unit STREQUAL shipped)
  message(FATAL_ERROR "deploy/systemd/magtensor@.service differs from what magtensor-launch --systemd writes:\n${unit}")
endif()
message(STATUS "installed into ${PREFIX}; programs and manifests use the installed files")
