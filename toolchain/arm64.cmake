# Cross build for a companion computer on a PX4 or ArduPilot vehicle (a Raspberry Pi 3, 4 or 5
# class board: 64-bit ARMv8-A), with Debian 12's aarch64-linux-gnu toolchain, for drone_app
# --platform companion. Fully static, so that one file runs on whichever distribution the board
# has. Target libraries come from Debian's arm64 packages, unpacked by toolchain/fetch-target-deps
# into ALIGHT_TARGET_DEPS (cmake/target_deps.cmake).
include("${CMAKE_CURRENT_LIST_DIR}/static-target.cmake")
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(ALIGHT_TARGET_TRIPLET aarch64-linux-gnu)

set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_FLAGS_INIT "-march=armv8-a")

find_program(ALIGHT_QEMU_AARCH64 qemu-aarch64)
if(ALIGHT_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${ALIGHT_QEMU_AARCH64}")
endif()
