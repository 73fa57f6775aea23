find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco videoio highgui)
# A maintained derivative-free optimiser with bounds, for `tune` (Debian's libnlopt-cxx-dev).
# CRC-32 for the MCAP export and the marker PNG's resolution chunk (Debian's zlib1g-dev).
find_package(ZLIB REQUIRED)
find_package(NLopt REQUIRED CONFIG PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx NO_DEFAULT_PATH)

add_library(alight_vision
  vision/marker_detector.cpp
  vision/marker_reader.cpp
  vision/line_fit.cpp
  vision/marker_pose.cpp
  vision/marker_sheet.cpp
  vision/calibration.cpp
  vision/target_measurement.cpp
)
add_library(alight::vision ALIAS alight_vision)
target_include_directories(alight_vision PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(alight_vision PUBLIC alight::common ${OpenCV_LIBS} PRIVATE ZLIB::ZLIB alight_warnings)
# OpenCV 4.6's headers mix enum types in arithmetic, which C++20 deprecates.
target_compile_options(alight_vision PUBLIC -Wno-deprecated-enum-enum-conversion)

# The rig's hand-eye, time-offset and platform-body calibration (Eigen's Levenberg-Marquardt).
add_library(alight_rig rig/rig_calibration.cpp)
add_library(alight::rig ALIAS alight_rig)
target_link_libraries(alight_rig PUBLIC alight::common PRIVATE alight_warnings)

add_library(alight_estimation estimation/target_filter.cpp estimation/stamp_offset.cpp)
add_library(alight::estimation ALIAS alight_estimation)
target_link_libraries(alight_estimation PUBLIC alight::common PRIVATE alight_warnings)

add_library(alight_ground
  frame_annotator.cpp
  command_client.cpp
  filter_tuning.cpp
  frame_handler.cpp
  ground_setup.cpp
  log_commands.cpp
  log_images.cpp
  log_mcap.cpp
  mcap_writer.cpp
  session_pipeline.cpp
  video_sink.cpp
  mocap_command.cpp
  drone_sessions.cpp
  operator_console.cpp
  process_memory.cpp
  rig_commands.cpp
  safe_names.cpp
  terminal.cpp
  vision_commands.cpp
)
add_library(alight::ground ALIAS alight_ground)
target_link_libraries(alight_ground
  PUBLIC alight::protocol alight::common alight::vision alight::vrpn alight::estimation alight::rig
  PRIVATE NLopt::nlopt_cxx nlohmann_json::nlohmann_json ZLIB::ZLIB alight_warnings)

add_executable(ground_station main.cpp)
target_link_libraries(ground_station PRIVATE alight_ground alight::link alight_warnings)
set_target_properties(ground_station PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS ground_station)
