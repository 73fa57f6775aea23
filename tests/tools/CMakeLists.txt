add_executable(vrpn_test_server vrpn_test_server.cpp)
target_link_libraries(vrpn_test_server PRIVATE alight::vrpn CLI11::CLI11 alight_warnings)
set_target_properties(vrpn_test_server PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
