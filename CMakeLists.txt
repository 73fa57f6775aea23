cmake_minimum_required(VERSION 3.25)
project(alight VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ALIGHT_BUILD_TESTS "Build the unit and integration tests" ON)
option(ALIGHT_BUILD_BENCH "Build the benchmarks in tests/bench" ON)
option(ALIGHT_BUILD_FUZZ "Build the libFuzzer targets with clang (ExternalProject)" ON)
option(ALIGHT_BUILD_GROUND "Build ground_station (needs a host toolchain)" ON)
set(ALIGHT_FUZZ_SECONDS 15 CACHE STRING "Seconds each fuzz target runs under ctest")

include(GNUInstallDirs)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

add_library(alight_warnings INTERFACE)
target_compile_options(alight_warnings INTERFACE -Wall -Wextra -Wpedantic)

find_package(Threads REQUIRED)
if(CMAKE_CROSSCOMPILING)
  set(ALIGHT_TARGET_DEPS "" CACHE PATH "Unpacked target packages (toolchain/fetch-target-deps)")
  include(cmake/target_deps.cmake)
else()
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(Boost 1.74 REQUIRED)
  find_package(spdlog REQUIRED)
  find_package(yaml-cpp REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
  pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
endif()

if(ALIGHT_BUILD_GROUND)
  # Every JSON the host side writes (the simulator's summary, detect's lines, the log
  # commands' reports): one library that escapes every string and writes no NaN.
  find_package(nlohmann_json 3.11 REQUIRED)
endif()

add_subdirectory(common)
add_subdirectory(protocol)
add_subdirectory(drone_app)
if(ALIGHT_BUILD_GROUND)
  add_subdirectory(sim)
  add_subdirectory(ground_station)
endif()

# `cmake --install` (or the .deb below): the binaries, and under share/alight the files they
# find from their own path (config/; for `log plot`, tools/plot_log.py and the plotting it
# shares with the demo); the README and docs/ beside the licence in the doc directory.
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/alight/config)
if(ALIGHT_BUILD_GROUND)
  install(PROGRAMS tools/plot_log.py tools/plot_flight.py DESTINATION ${CMAKE_INSTALL_DATADIR}/alight/tools)
endif()
install(FILES README.md LICENSE CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs DESTINATION ${CMAKE_INSTALL_DOCDIR})

# `cpack -G DEB` in the build directory (./alight package): a Debian package whose
# dependencies dpkg-shlibdeps reads off the binaries' libraries, plus Debian's python3 and
# matplotlib for `log plot`.
set(CPACK_PACKAGE_NAME alight)
set(CPACK_PACKAGE_VENDOR "alight developers")
set(CPACK_PACKAGE_CONTACT "alight developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Vision-based landing of a quadrotor on a moving platform: drone_app and ground_station")
set(CPACK_PACKAGE_DESCRIPTION
    "The ground station detects a nested ArUco marker in the drone's images, filters and predicts the
platform's state and answers the drone over TCP; drone_app flies the landing. Motion capture (VRPN)
feeds both; a simulator flies the closed loop through both binaries.")
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-matplotlib")
include(CPack)

if(ALIGHT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
