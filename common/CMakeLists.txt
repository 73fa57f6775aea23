add_library(alight_common
  camera_config.cpp
  camera_model.cpp
  cli.cpp
  clock.cpp
  config.cpp
  coordinated_turn.cpp
  csv_field.cpp
  fixed_rate_loop.cpp
  frame_check.cpp
  histogram.cpp
  logging.cpp
  marker_layout.cpp
  pose_track.cpp
  printable.cpp
  quaternion.cpp
  realtime.cpp
  service_loop.cpp
  shipped_files.cpp
)
add_library(alight::common ALIAS alight_common)
target_include_directories(alight_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(alight_common
  PUBLIC Eigen3::Eigen yaml-cpp spdlog::spdlog CLI11::CLI11 Boost::headers Threads::Threads
  PRIVATE alight_warnings)
target_compile_definitions(alight_common PUBLIC ALIGHT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                                                ALIGHT_VERSION="${PROJECT_VERSION}")
# An installed binary's shipped files, relative to the binary (see shipped_files.hpp).
file(RELATIVE_PATH alight_installed_share "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_DATADIR}/alight")
set_source_files_properties(shipped_files.cpp PROPERTIES COMPILE_DEFINITIONS
                            "ALIGHT_INSTALLED_SHARE_DIR=\"${alight_installed_share}\";ALIGHT_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
