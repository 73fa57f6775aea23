alight_test(link_test SOURCES link_loopback_test.cpp signed_link_test.cpp LIBS alight::link SERIAL "*At60Hz*")

if(ALIGHT_BUILD_GROUND)  # the script drives both binaries
  add_test(NAME binaries.start_connect_stop_and_config_errors
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/binaries_test.sh ${PROJECT_BINARY_DIR}/bin ${PROJECT_BINARY_DIR}/tests)
  set_tests_properties(binaries.start_connect_stop_and_config_errors PROPERTIES TIMEOUT 120)
endif()

alight_test(vrpn_loopback_test SOURCES vrpn_loopback_test.cpp LIBS alight::vrpn)
target_compile_definitions(vrpn_loopback_test PRIVATE ALIGHT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")

if(ALIGHT_BUILD_GROUND)
  alight_test(pipeline_loopback_test SOURCES pipeline_loopback_test.cpp LIBS alight::link alight::sim_render
    SERIAL "*Saturated*")
  target_compile_definitions(pipeline_loopback_test PRIVATE ALIGHT_BIN_DIR="${PROJECT_BINARY_DIR}/bin"
                                                            ALIGHT_TEST_OUTPUT_DIR="${PROJECT_BINARY_DIR}/tests")
  add_dependencies(pipeline_loopback_test ground_station)
endif()

alight_test(flight_runner_test SOURCES flight_runner_test.cpp LIBS alight_drone)
if(CMAKE_CROSSCOMPILING)
  target_compile_definitions(flight_runner_test PRIVATE ALIGHT_TEST_UNDER_EMULATOR=1)
endif()
# The test replaces operator new to count the control loop's allocations; GCC 12 then warns
# that the matching delete frees what "another" new returned, which is the point.
target_compile_options(flight_runner_test PRIVATE -Wno-mismatched-new-delete)

alight_test(companion_test SOURCES companion_test.cpp LIBS alight_companion alight::link)

if(ALIGHT_BUILD_GROUND)
  alight_test(mavlink_port_test SOURCES mavlink_port_test.cpp LIBS alight::protocol util)
endif()

if(ALIGHT_BUILD_GROUND)
  alight_test(station_hardening_test SOURCES station_hardening_test.cpp LIBS alight::link SERIAL "*Flood*")
  target_compile_definitions(station_hardening_test PRIVATE ALIGHT_BIN_DIR="${PROJECT_BINARY_DIR}/bin"
                                                            ALIGHT_TEST_OUTPUT_DIR="${PROJECT_BINARY_DIR}/tests")
  add_dependencies(station_hardening_test ground_station)
endif()

if(ALIGHT_BUILD_GROUND)  # a 400 MB generated log and a crafted one through ground_station's log commands
  # Under AddressSanitizer the freed buffers it holds in quarantine (256 MB) count in the RSS:
  # the commands run, the memory bound is not checked.
  if(CMAKE_CXX_FLAGS MATCHES "sanitize=address")
    set(_log_limit)
  else()
    set(_log_limit --limit-mb 200)
  endif()
  add_test(NAME log_files.large_and_crafted_logs_read_in_bounded_memory
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bench/bench_log_files.py --bin ${PROJECT_BINARY_DIR}/bin
            --tools ${PROJECT_BINARY_DIR}/tests --megabytes 400 ${_log_limit} --work ${CMAKE_CURRENT_BINARY_DIR}/log_files)
  set_tests_properties(log_files.large_and_crafted_logs_read_in_bounded_memory PROPERTIES TIMEOUT 600)
endif()

if(ALIGHT_BUILD_GROUND)
  alight_test(mocap_hardening_test SOURCES mocap_hardening_test.cpp LIBS alight::vrpn)
  target_compile_definitions(mocap_hardening_test PRIVATE ALIGHT_BIN_DIR="${PROJECT_BINARY_DIR}/bin"
                                                          ALIGHT_TEST_OUTPUT_DIR="${PROJECT_BINARY_DIR}/tests"
                                                          ALIGHT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  add_dependencies(mocap_hardening_test ground_station)
endif()
