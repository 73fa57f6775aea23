# Built by tests/fuzz/CMakeLists.txt as an ExternalProject with clang (libFuzzer is clang's).
cmake_minimum_required(VERSION 3.25)
project(alight_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)

set(root ${CMAKE_CURRENT_SOURCE_DIR}/../../..)
set(protocol_sources
  ${root}/protocol/codec.cpp
  ${root}/protocol/crc32c.cpp
  ${root}/protocol/errors.cpp
  ${root}/protocol/frame.cpp
  ${root}/protocol/messages.cpp
  ${root}/protocol/wire.cpp)

# fuzz_NAME from fuzz_NAME.cpp and the sources it needs.
function(fuzz_target name)
  add_executable(fuzz_${name} fuzz_${name}.cpp ${ARGN})
  target_include_directories(fuzz_${name} PRIVATE ${root})
  target_link_libraries(fuzz_${name} PRIVATE Eigen3::Eigen Boost::headers)
  target_compile_options(fuzz_${name} PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

fuzz_target(frame_decoder ${protocol_sources})
fuzz_target(vrpn ${root}/protocol/vrpn/client_session.cpp ${root}/protocol/vrpn/mocap_types.cpp
  ${root}/protocol/vrpn/wire.cpp)
fuzz_target(flight_log ${protocol_sources} ${root}/protocol/log/flight_log.cpp)
fuzz_target(mavlink ${root}/protocol/mavlink/frame.cpp ${root}/protocol/mavlink/messages.cpp ${root}/protocol/wire.cpp
  ${root}/protocol/errors.cpp)
# Signing's SHA-256 (Debian's libsodium-dev, as the protocol library links it).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
target_link_libraries(fuzz_mavlink PRIVATE PkgConfig::SODIUM)
fuzz_target(flight_core ${root}/drone_app/flight_core.cpp ${root}/drone_app/mission/mission.cpp
  ${root}/drone_app/mission/calibration_pattern.cpp
  ${root}/drone_app/control/attitude_estimator.cpp ${root}/drone_app/control/quadrotor_control.cpp
  ${root}/drone_app/control/land_detector.cpp ${root}/drone_app/control/vertical_speed.cpp
  ${root}/common/quaternion.cpp)
