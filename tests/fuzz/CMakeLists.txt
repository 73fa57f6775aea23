# The fuzz targets need clang's libFuzzer while the project builds with GCC, so they are a
# separate CMake project built with clang, rebuilt incrementally with everything else.
include(ExternalProject)
find_program(ALIGHT_CLANGXX NAMES clang++ clang++-14)
if(NOT ALIGHT_CLANGXX)
  message(FATAL_ERROR "clang++ not found: the fuzz targets need it (./alight installs it; or configure with -DALIGHT_BUILD_FUZZ=OFF)")
endif()

# Everything a peer, a file or a sensor can hand us: the link's frames, a VRPN server's stream
# and datagrams, a flight log, the flight core's inputs, and an autopilot's MAVLink stream.
set(fuzz_targets frame_decoder vrpn flight_log flight_core mavlink)
set(fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/targets-build)
set(fuzz_byproducts)
foreach(t ${fuzz_targets})
  list(APPEND fuzz_byproducts ${fuzz_bin}/fuzz_${t})
endforeach()
ExternalProject_Add(alight_fuzz_targets
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/targets
  BINARY_DIR ${fuzz_bin}
  CMAKE_ARGS
    -DCMAKE_CXX_COMPILER=${ALIGHT_CLANGXX}
    -DCMAKE_BUILD_TYPE=RelWithDebInfo
    -DCMAKE_CXX_COMPILER_LAUNCHER=${CCACHE_PROGRAM}
  CMAKE_GENERATOR Ninja
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS ${fuzz_byproducts})

# Each run starts from the committed seeds; what it finds goes to a scratch directory, not into
# the source tree. `./alight fuzz TARGET SECONDS` runs one longer, the same way.
foreach(t ${fuzz_targets})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus-work/${t})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME fuzz.${t}
    COMMAND ${fuzz_bin}/fuzz_${t}
      -max_total_time=${ALIGHT_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
      ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  # It keeps a core busy for its whole run: alone, it cannot starve the timing-sensitive link tests.
  set_tests_properties(fuzz.${t} PROPERTIES TIMEOUT 600 LABELS fuzz RUN_SERIAL ON)
endforeach()
