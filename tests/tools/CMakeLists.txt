add_executable(vrpn_test_server vrpn_test_server.cpp)
target_link_libraries(vrpn_test_server PRIVATE alight::vrpn CLI11::CLI11 alight_warnings)
set_target_properties(vrpn_test_server PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)

if(ALIGHT_BUILD_GROUND)  # for the tests and benchmarks of ground_station's log commands
  add_executable(make_flight_log make_flight_log.cpp)
  target_link_libraries(make_flight_log PRIVATE alight::protocol CLI11::CLI11 alight_warnings)
  set_target_properties(make_flight_log PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
endif()

add_test(NAME tools.campaign_stats COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/campaign_stats_test.py)
add_test(NAME tools.campaign_table COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/campaign_table_test.py)
add_test(NAME tools.bench_tables COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench_tables_test.py)
add_test(NAME tools.alight_help COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/alight_script_test.py)
add_test(NAME tools.plot_flight COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_flight_test.py)
if(ALIGHT_BUILD_GROUND)
  add_test(NAME tools.debian_package
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/package_test.py ${PROJECT_BINARY_DIR})
  set_tests_properties(tools.debian_package PROPERTIES TIMEOUT 300)
endif()
if(ALIGHT_BUILD_GROUND)
  add_test(NAME docs.reference
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/gen_reference.py --bin ${PROJECT_BINARY_DIR}/bin --check)
endif()
add_test(NAME tools.docs_links COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs_links_test.py)
