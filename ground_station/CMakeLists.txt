add_library(alight_ground
  frame_handler.cpp
)
target_link_libraries(alight_ground
  PUBLIC alight::protocol alight::common
  PRIVATE alight_warnings)

add_executable(ground_station main.cpp mocap_command.cpp)
target_link_libraries(ground_station PRIVATE alight_ground alight::link alight::vrpn alight_warnings)
set_target_properties(ground_station PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
