# Cross build for a companion computer on a PX4 or ArduPilot vehicle (a Raspberry Pi 3, 4 or 5
# class board: 64-bit ARMv8-A), with Debian 12's aarch64-linux-gnu toolchain. drone_app only, for
# --platform companion. Fully static, so that one file runs on whichever distribution the board
# has. Target libraries come from Debian's arm64 packages, unpacked by toolchain/fetch-target-deps
# into ALIGHT_TARGET_DEPS (cmake/target_deps.cmake).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(ALIGHT_TARGET_TRIPLET aarch64-linux-gnu)

set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_FLAGS_INIT "-march=armv8-a")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-static -pthread")

# Only the unpacked arm64 packages may provide libraries; host headers that are the same on every
# architecture (Boost, Eigen, spdlog, fmt, CLI11) are used from /usr/include.
set(CMAKE_FIND_ROOT_PATH "${ALIGHT_TARGET_DEPS}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)

find_program(ALIGHT_QEMU_AARCH64 qemu-aarch64)
if(ALIGHT_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${ALIGHT_QEMU_AARCH64}")
endif()
