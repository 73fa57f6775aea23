# Built by tests/fuzz/CMakeLists.txt as an ExternalProject with clang (libFuzzer is clang's).
cmake_minimum_required(VERSION 3.25)
project(alight_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)

set(root ${CMAKE_CURRENT_SOURCE_DIR}/../../..)
add_executable(fuzz_frame_decoder
  fuzz_frame_decoder.cpp
  ${root}/protocol/codec.cpp
  ${root}/protocol/crc32c.cpp
  ${root}/protocol/errors.cpp
  ${root}/protocol/frame.cpp
  ${root}/protocol/messages.cpp
  ${root}/protocol/wire.cpp)
target_include_directories(fuzz_frame_decoder PRIVATE ${root})
target_link_libraries(fuzz_frame_decoder PRIVATE Eigen3::Eigen Boost::headers)
target_compile_options(fuzz_frame_decoder PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_link_options(fuzz_frame_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
