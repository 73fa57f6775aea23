add_library(alight_protocol
  clock_sync.cpp
  codec.cpp
  crc32c.cpp
  errors.cpp
  frame.cpp
  image_codec.cpp
  messages.cpp
  wire.cpp
  auth.cpp
  log/flight_log.cpp
  log/recorder.cpp
  mavlink/autopilot_pose.cpp
  mavlink/frame.cpp
  mavlink/landing_target.cpp
  mavlink/landing_target_link.cpp
  mavlink/mavlink_params.cpp
  mavlink/mavlink_port.cpp
  mavlink/messages.cpp
  mavlink/timesync.cpp
  mavlink/output_address.cpp
  mavlink/transport.cpp
  vrpn/client_session.cpp
  vrpn/mocap_types.cpp
  vrpn/wire.cpp
)
add_library(alight::protocol ALIAS alight_protocol)
target_link_libraries(alight_protocol
  PUBLIC alight::common Eigen3::Eigen Boost::headers
  PRIVATE PkgConfig::TURBOJPEG PkgConfig::SODIUM alight_warnings)

add_library(alight_vrpn
  vrpn/mocap_client.cpp
  vrpn/mocap_feed.cpp
  vrpn/mocap_params.cpp
  vrpn/mocap_server.cpp
)
add_library(alight::vrpn ALIAS alight_vrpn)
target_link_libraries(alight_vrpn
  PUBLIC alight::protocol Boost::headers Threads::Threads spdlog::spdlog
  PRIVATE alight_warnings)

add_subdirectory(link)
