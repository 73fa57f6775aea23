alight_test(common_test
  SOURCES
    common/clock_loop_test.cpp
    common/histogram_test.cpp
    common/quaternion_test.cpp
    common/params_test.cpp
    common/logging_test.cpp
    common/config_path_test.cpp
    common/csv_field_test.cpp
    common/frame_check_test.cpp
  LIBS alight::common)

alight_test(protocol_test
  SOURCES
    protocol/codec_test.cpp
    protocol/mavlink_test.cpp
    protocol/frame_decoder_test.cpp
    protocol/image_codec_test.cpp
    protocol/clock_sync_test.cpp
    protocol/crc32c_test.cpp
    protocol/flight_log_test.cpp
    protocol/auth_test.cpp
    protocol/landing_target_test.cpp
  LIBS alight::protocol)

alight_test(vrpn_test
  SOURCES
    protocol/vrpn/wire_test.cpp
    protocol/vrpn/client_session_test.cpp
    protocol/vrpn/mocap_feed_params_test.cpp
  LIBS alight::vrpn)
target_compile_definitions(vrpn_test PRIVATE ALIGHT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")

if(ALIGHT_BUILD_GROUND)
  alight_test(target_filter_test
    SOURCES ground_station/target_filter_test.cpp ground_station/stamp_offset_test.cpp
    LIBS alight::estimation)
  alight_test(vision_test
    SOURCES ground_station/vision_test.cpp
    LIBS alight::vision alight::sim_render)
  alight_test(vision_range_test
    SOURCES ground_station/vision_range_test.cpp
    LIBS alight::vision alight::sim_render)
  alight_test(detector_vs_opencv_test
    SOURCES ground_station/detector_vs_opencv_test.cpp
    LIBS alight::vision alight::sim_render)
  alight_test(camera_sim_detection_test
    SOURCES ground_station/camera_sim_detection_test.cpp
    LIBS alight::vision alight::sim)
  alight_test(camera_errors_test
    SOURCES ground_station/camera_errors_test.cpp
    LIBS alight::vision alight::sim)
  alight_test(rig_calibration_test
    SOURCES ground_station/rig_calibration_test.cpp
    LIBS alight::rig)
  alight_test(vision_commands_test
    SOURCES ground_station/vision_commands_test.cpp
    LIBS alight::ground alight::sim_render)
  alight_test(frame_handler_test
    SOURCES ground_station/frame_handler_test.cpp
    LIBS alight::ground alight::sim_render)
  alight_test(filter_tuning_test
    SOURCES ground_station/filter_tuning_test.cpp
    LIBS alight::ground)
  alight_test(log_commands_test
    SOURCES ground_station/log_commands_test.cpp
    LIBS alight::ground alight::link)
  # Needs node and tests/tools/node_modules (./alight test runs npm ci there).
  alight_test(log_export_test
    SOURCES ground_station/log_mcap_test.cpp ground_station/log_images_test.cpp
    LIBS alight::ground alight::link nlohmann_json::nlohmann_json)
  target_compile_definitions(log_export_test PRIVATE ALIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # node-mavlink (tests/tools) on the host: no Node.js under QEMU.
  alight_test(mavlink_interop_test
    SOURCES protocol/mavlink_interop_test.cpp
    LIBS alight::protocol nlohmann_json::nlohmann_json)
  target_compile_definitions(mavlink_interop_test PRIVATE ALIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  alight_test(autopilot_pose_test
    SOURCES protocol/autopilot_pose_test.cpp
    LIBS alight::protocol nlohmann_json::nlohmann_json)
  target_compile_definitions(autopilot_pose_test PRIVATE ALIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  alight_test(operator_console_test
    SOURCES ground_station/operator_console_test.cpp ground_station/drone_sessions_test.cpp
    LIBS alight::ground util)
  alight_test(frame_annotator_test
    SOURCES ground_station/frame_annotator_test.cpp ground_station/video_sink_test.cpp
    LIBS alight::ground alight::sim_render)
  foreach(t vision_test vision_range_test vision_commands_test frame_handler_test frame_annotator_test log_commands_test
      log_export_test filter_tuning_test)
    target_compile_definitions(${t} PRIVATE ALIGHT_TEST_OUTPUT_DIR="${PROJECT_BINARY_DIR}/tests")
  endforeach()
endif()

alight_test(drone_control_test
  SOURCES drone_app/control_test.cpp drone_app/mission_test.cpp drone_app/attitude_estimator_test.cpp
    drone_app/flight_core_test.cpp drone_app/command_latch_test.cpp drone_app/landing_sensors_test.cpp
    drone_app/pose_history_test.cpp
  LIBS alight_drone)

alight_test(ardrone2_test SOURCES drone_app/ardrone2_test.cpp LIBS alight_ardrone2 SERIAL "MotorBoard.NoSpeedFrame*")
alight_test(v4l2_camera_test SOURCES drone_app/v4l2_camera_test.cpp LIBS alight_v4l2)

if(ALIGHT_BUILD_GROUND)
  alight_test(sim_test SOURCES sim/sim_test.cpp sim/lab_errors_test.cpp LIBS alight::sim)
  alight_test(sim_platform_test SOURCES drone_app/sim_platform_test.cpp LIBS alight_drone_sim)
  alight_test(precland_autopilot_test SOURCES drone_app/precland_autopilot_test.cpp LIBS alight_drone_sim)
  alight_test(v4l2_mjpeg_test SOURCES drone_app/v4l2_mjpeg_test.cpp LIBS alight_v4l2)
endif()
