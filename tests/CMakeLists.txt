if(NOT TARGET GTest::gtest)
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

# SERIAL: a gtest filter of the tests that run alone. Either they are paced and miss their pace
# when the other core is busy (most under QEMU), or they load both cores on purpose and would
# make the paced ones miss theirs.
# Under QEMU (the AR.Drone 2 build) floating point is emulated in software: a closed-loop
# control test that takes a second on the host takes minutes there.
if(CMAKE_CROSSCOMPILING)
  set(alight_test_timeout 900)
else()
  set(alight_test_timeout 300)
endif()
function(alight_test name)
  cmake_parse_arguments(ARG "" "SERIAL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main alight_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  if(ARG_SERIAL)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${ARG_SERIAL}" PROPERTIES TIMEOUT ${alight_test_timeout})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${ARG_SERIAL}" PROPERTIES TIMEOUT ${alight_test_timeout}
                         RUN_SERIAL TRUE)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${alight_test_timeout})
  endif()
endfunction()

add_subdirectory(unit)
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME deploy_ardrone2.fake_drone COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/deploy_test.py)
  set_tests_properties(deploy_ardrone2.fake_drone PROPERTIES TIMEOUT 120)
endif()
add_subdirectory(tools)
add_subdirectory(integration)
if(ALIGHT_BUILD_GROUND)
  add_subdirectory(closedloop)
endif()
# The drone's kernel is 2.6.32 and QEMU is not: every system call the cross-built binaries
# make is checked against what that kernel has (toolchain/syscall-audit). The 60 Hz pacing test
# is left out of it: the tracer slows the emulated binary below 60 Hz; it runs untraced above.
# So are FlightCore's closed-loop flights (pure computation, no system call, and minutes under
# the tracer) and FlightRunner's whole landing, whose loop-rate checks the tracer's slowing
# fails; the runner's calls are traced in its kill test, and the landing runs untraced above.
if(CMAKE_CROSSCOMPILING AND ALIGHT_QEMU_ARM)
  set(_t ${PROJECT_BINARY_DIR}/tests)
  add_test(NAME syscall_audit.linux_2_6_32
    COMMAND ${PROJECT_SOURCE_DIR}/toolchain/syscall-audit --qemu ${ALIGHT_QEMU_ARM}
      --source-root ${PROJECT_SOURCE_DIR} --report ${PROJECT_BINARY_DIR}/syscall-audit.txt
      -- $<TARGET_FILE:drone_app>@4 --platform none
      -- $<TARGET_FILE:drone_app>\#1 --platform ardrone2
      -- ${_t}/common_test -- ${_t}/protocol_test -- ${_t}/vrpn_test -- ${_t}/drone_control_test --gtest_filter=-FlightCore.*
      -- ${_t}/ardrone2_test -- ${_t}/link_test --gtest_filter=-*At60Hz*
      -- ${_t}/vrpn_loopback_test -- ${_t}/flight_runner_test --gtest_filter=-*FliesAWholeLanding*)
  # Alone: it runs eight binaries under QEMU's tracer, and beside it the 60 Hz link tests
  # under emulation miss their pacing.
  set_tests_properties(syscall_audit.linux_2_6_32 PROPERTIES TIMEOUT 1200 RUN_SERIAL TRUE)
  add_executable(syscall_probe tools/syscall_probe.cpp)
  add_test(NAME syscall_audit.rejects_accept4
    COMMAND ${PROJECT_SOURCE_DIR}/toolchain/syscall-audit --qemu ${ALIGHT_QEMU_ARM} -- $<TARGET_FILE:syscall_probe>)
  set_tests_properties(syscall_audit.rejects_accept4 PROPERTIES
    PASS_REGULAR_EXPRESSION "FAIL: syscall_probe: accept4 \\(Linux 2.6.36\\) has no fallback")
endif()
# The cross-built binary itself, under the emulator: the companion platform reads its shipped
# configuration and stops at the missing camera, saying so.
if(CMAKE_CROSSCOMPILING)
  add_test(NAME drone_app.companion_reads_its_config_and_names_a_missing_camera
    COMMAND drone_app --platform companion --set companion.camera_device=/no/video9
            --set mavlink.output=udp://127.0.0.1:14540)
  set_tests_properties(drone_app.companion_reads_its_config_and_names_a_missing_camera PROPERTIES
    PASS_REGULAR_EXPRESSION "companion: camera: /no/video9: open: No such file or directory")
endif()
if(ALIGHT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(ALIGHT_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
