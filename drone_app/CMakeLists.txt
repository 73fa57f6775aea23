add_library(alight_drone
  drone_params.cpp
  control/attitude_estimator.cpp
  control/control_params.cpp
  control/quadrotor_control.cpp
  mission/mission.cpp
  flight_core.cpp
  flight_runner.cpp
)
target_link_libraries(alight_drone
  PUBLIC alight::common alight::protocol alight::link
  PRIVATE alight_warnings)

add_executable(drone_app main.cpp)
target_link_libraries(drone_app PRIVATE alight_drone alight::link alight_warnings)
set_target_properties(drone_app PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
