add_library(alight_protocol
  clock_sync.cpp
  codec.cpp
  crc32c.cpp
  errors.cpp
  frame.cpp
  image_codec.cpp
  messages.cpp
  wire.cpp
  vrpn/client_session.cpp
  vrpn/mocap_types.cpp
  vrpn/wire.cpp
)
add_library(alight::protocol ALIAS alight_protocol)
target_link_libraries(alight_protocol
  PUBLIC alight::common Eigen3::Eigen Boost::headers
  PRIVATE PkgConfig::TURBOJPEG alight_warnings)

add_subdirectory(link)
