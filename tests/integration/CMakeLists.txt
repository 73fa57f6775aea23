alight_test(link_test SOURCES link_loopback_test.cpp LIBS alight::link)

add_test(NAME binaries.start_connect_stop_and_config_errors
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/binaries_test.sh ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(binaries.start_connect_stop_and_config_errors PROPERTIES TIMEOUT 120)
