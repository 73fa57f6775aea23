# Cross build for the Parrot AR.Drone 2.0 (TI OMAP3630: ARM Cortex-A8, VFPv3 + NEON), with Debian
# 12's arm-linux-gnueabihf toolchain. Fully static: the drone's BusyBox userland and its old
# uClibc/glibc offer nothing we can link against. Target libraries come from Debian's armhf
# packages, unpacked by toolchain/fetch-target-deps into ALIGHT_TARGET_DEPS (cmake/target_deps.cmake).
include("${CMAKE_CURRENT_LIST_DIR}/static-target.cmake")
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(ALIGHT_TARGET_TRIPLET arm-linux-gnueabihf)

set(CMAKE_CXX_COMPILER arm-linux-gnueabihf-g++)
set(CMAKE_C_COMPILER arm-linux-gnueabihf-gcc)
# -Wno-psabi: GCC notes that passing some structs changed ABI in GCC 7.1; everything here is
# linked statically from one compiler, so no object built by an older GCC can meet ours.
set(CMAKE_CXX_FLAGS_INIT "-march=armv7-a -mtune=cortex-a8 -mfpu=neon -mfloat-abi=hard -Wno-psabi")

# Tests run under user-mode QEMU reporting the drone's kernel release, so a code path that checks
# uname sees what the drone will show it.
find_program(ALIGHT_QEMU_ARM qemu-arm)
if(ALIGHT_QEMU_ARM)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${ALIGHT_QEMU_ARM};-r;2.6.32.9")
endif()
