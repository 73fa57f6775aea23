add_library(alight_link
  connection.cpp
  link_client.cpp
  link_params.cpp
  link_server.cpp
)
add_library(alight::link ALIAS alight_link)
target_link_libraries(alight_link
  PUBLIC alight::protocol Boost::headers Threads::Threads spdlog::spdlog
  PRIVATE alight_warnings)
