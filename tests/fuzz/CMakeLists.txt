# The fuzz targets need clang's libFuzzer while the project builds with GCC, so they are a
# separate CMake project built with clang, rebuilt incrementally with everything else.
include(ExternalProject)
find_program(ALIGHT_CLANGXX NAMES clang++ clang++-14)
if(NOT ALIGHT_CLANGXX)
  message(FATAL_ERROR "clang++ not found: the fuzz targets need it (./alight installs it; or configure with -DALIGHT_BUILD_FUZZ=OFF)")
endif()

set(fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/targets-build)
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
  BUILD_BYPRODUCTS ${fuzz_bin}/fuzz_frame_decoder)

# Each run starts from the committed seeds; what it finds goes to a scratch directory, not into
# the source tree.
set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus-work/frame_decoder)
file(MAKE_DIRECTORY ${work})
add_test(NAME fuzz.frame_decoder
  COMMAND ${fuzz_bin}/fuzz_frame_decoder
    -max_total_time=${ALIGHT_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
    ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/frame_decoder)
# It keeps a core busy for its whole run: alone, it cannot starve the timing-sensitive link tests.
set_tests_properties(fuzz.frame_decoder PROPERTIES TIMEOUT 600 LABELS fuzz RUN_SERIAL ON)
