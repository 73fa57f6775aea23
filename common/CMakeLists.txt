add_library(alight_common
  camera_config.cpp
  camera_model.cpp
  cli.cpp
  clock.cpp
  config.cpp
  csv_field.cpp
  fixed_rate_loop.cpp
  histogram.cpp
  logging.cpp
  marker_layout.cpp
  pose_track.cpp
  printable.cpp
  quaternion.cpp
  realtime.cpp
  service_loop.cpp
)
add_library(alight::common ALIAS alight_common)
target_include_directories(alight_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(alight_common
  PUBLIC Eigen3::Eigen yaml-cpp spdlog::spdlog CLI11::CLI11 Boost::headers Threads::Threads
  PRIVATE alight_warnings)
target_compile_definitions(alight_common PUBLIC ALIGHT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                                                ALIGHT_VERSION="${PROJECT_VERSION}")
