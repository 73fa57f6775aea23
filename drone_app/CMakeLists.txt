add_library(alight_drone
  drone_params.cpp
  mission_params.cpp
  control/attitude_estimator.cpp
  control/land_detector.cpp
  control/vertical_speed.cpp
  control/control_params.cpp
  control/quadrotor_control.cpp
  mission/calibration_pattern.cpp
  mission/mission.cpp
  flight_core.cpp
  flight_runner.cpp
  image_frame_builder.cpp
  pose_history.cpp
  runner_params.cpp
)
target_link_libraries(alight_drone
  PUBLIC alight::common alight::protocol alight::link
  PRIVATE alight_warnings)

# A V4L2 camera: the AR.Drone 2's bottom one, a companion computer's.
add_library(alight_v4l2
  platform/v4l2/camera_format.cpp
  platform/v4l2/v4l2_camera.cpp
)
target_link_libraries(alight_v4l2 PUBLIC alight_drone PRIVATE alight_warnings)

# The AR.Drone 2's devices. Built on the host as well, where its unit tests run against
# pseudo-terminals and fakes; the device nodes exist only on the drone.
add_library(alight_ardrone2
  platform/ardrone2/ardrone2_params.cpp
  platform/ardrone2/battery_adc.cpp
  platform/ardrone2/gpio.cpp
  platform/ardrone2/imu_calibration.cpp
  platform/ardrone2/motor_board.cpp
  platform/ardrone2/motor_protocol.cpp
  platform/ardrone2/motor_safety.cpp
  platform/ardrone2/navboard.cpp
  platform/ardrone2/navboard_protocol.cpp
  platform/ardrone2/serial_port.cpp
  platform/ardrone2/twl4030_battery.cpp
)
target_link_libraries(alight_ardrone2 PUBLIC alight_drone alight_v4l2 PRIVATE alight_warnings)

# A PX4 or ArduPilot vehicle's companion computer.
add_library(alight_companion
  platform/companion/autopilot_pose_input.cpp
  platform/companion/companion_params.cpp
  platform/companion/companion_runner.cpp
)
target_link_libraries(alight_companion PUBLIC alight_drone alight_v4l2 PRIVATE alight_warnings)

add_executable(drone_app main.cpp)
target_link_libraries(drone_app PRIVATE alight_drone alight_ardrone2 alight_companion alight::link alight::vrpn
                      alight_warnings)
set_target_properties(drone_app PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS drone_app)

# The sim platform needs the simulator (OpenCV), so it is built on the host only.
if(ALIGHT_BUILD_GROUND)
  add_library(alight_drone_sim
    platform/sim/in_process_mocap.cpp
    platform/sim/flight_report.cpp
    platform/sim/sim_devices.cpp
    platform/sim/sim_flight.cpp
    platform/sim/precland_autopilot.cpp
    platform/sim/autopilot_link.cpp
  )
  target_link_libraries(alight_drone_sim PUBLIC alight_drone alight::sim alight::vrpn
                        PRIVATE nlohmann_json::nlohmann_json alight_warnings)
  target_link_libraries(drone_app PRIVATE alight_drone_sim)
  target_compile_definitions(drone_app PRIVATE ALIGHT_HAVE_SIM)
endif()
