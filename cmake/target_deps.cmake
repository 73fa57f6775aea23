# Dependencies of a cross build, as imported targets under the names the host build's
# find_package calls give, so the rest of the tree does not know which build it is in.
# Static archives come from Debian's armhf or arm64 -dev packages unpacked by
# toolchain/fetch-target-deps (the toolchain file names the triplet); spdlog and fmt are used
# header-only (Debian ships them for those architectures as shared libraries only).
if(NOT EXISTS "${ALIGHT_TARGET_DEPS}/usr/lib/${ALIGHT_TARGET_TRIPLET}/libyaml-cpp.a")
  message(FATAL_ERROR "no target libraries in ALIGHT_TARGET_DEPS='${ALIGHT_TARGET_DEPS}': "
                      "run ./alight cross (it runs toolchain/fetch-target-deps)")
endif()
set(_alight_dep_include "${ALIGHT_TARGET_DEPS}/usr/include")
set(_alight_dep_lib "${ALIGHT_TARGET_DEPS}/usr/lib/${ALIGHT_TARGET_TRIPLET}")

function(alight_static_dep name archive)
  add_library(${name} STATIC IMPORTED GLOBAL)
  set_target_properties(${name} PROPERTIES IMPORTED_LOCATION "${_alight_dep_lib}/${archive}"
                                           INTERFACE_INCLUDE_DIRECTORIES "${_alight_dep_include}")
endfunction()

function(alight_header_dep name)
  add_library(${name} INTERFACE IMPORTED GLOBAL)
  if(ARGN)
    set_target_properties(${name} PROPERTIES ${ARGN})
  endif()
endfunction()

alight_static_dep(yaml-cpp libyaml-cpp.a)
alight_static_dep(PkgConfig::TURBOJPEG libturbojpeg.a)
alight_static_dep(PkgConfig::SODIUM libsodium.a)
alight_static_dep(GTest::gtest libgtest.a)
alight_static_dep(GTest::gmock libgmock.a)
alight_static_dep(GTest::gtest_main libgtest_main.a)
set_target_properties(GTest::gtest_main PROPERTIES INTERFACE_LINK_LIBRARIES GTest::gtest)
set_target_properties(GTest::gmock PROPERTIES INTERFACE_LINK_LIBRARIES GTest::gtest)

alight_header_dep(Boost::headers)
alight_header_dep(CLI11::CLI11)
alight_header_dep(Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES /usr/include/eigen3)
alight_header_dep(spdlog::spdlog INTERFACE_COMPILE_DEFINITIONS "FMT_HEADER_ONLY")
foreach(header boost/asio.hpp CLI/CLI.hpp eigen3/Eigen/Core spdlog/spdlog.h fmt/format.h)
  if(NOT EXISTS "/usr/include/${header}")
    message(FATAL_ERROR "/usr/include/${header} is missing: run ./alight deps (the host packages)")
  endif()
endforeach()
