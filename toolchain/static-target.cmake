# What the cross toolchain files share (ardrone2.cmake, arm64.cmake): a fully static Linux binary
# whose libraries come only from Debian's target packages that toolchain/fetch-target-deps
# unpacked into ALIGHT_TARGET_DEPS; host headers that are the same on every architecture
# (Boost, Eigen, spdlog, fmt, CLI11) are used from /usr/include (cmake/target_deps.cmake).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_EXE_LINKER_FLAGS_INIT "-static -pthread")
set(CMAKE_FIND_ROOT_PATH "${ALIGHT_TARGET_DEPS}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
