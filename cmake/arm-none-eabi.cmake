# Toolchain file: bare-metal Cortex-M4F (STM32F405-class) with Debian's gcc-arm-none-eabi
# 12.2 and newlib-nano. Used by the `mcu` presets:
#   cmake --workflow --preset mcu
#
# What it fixes for every target of the cross build (docs/design.md §8):
# the CPU/FPU/ABI, no exceptions/RTTI/thread-safe statics (no unwinder, no
# libstdc++ locking), one section per function/object so --gc-sections drops what is
# unused, and -ffp-contract=off so float results do not depend on whether the compiler
# fuses a*b+c into VFMA: the host firmware build uses the same flag, which is what makes
# the PIL comparison bit for bit possible.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "objcopy for the target")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "size for the target")

# Compiler checks build a static library: linking a bare-metal executable needs the
# project's startup code and linker script, which a try_compile does not have.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(_repetita_mcu_cpu "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(_repetita_mcu_common "${_repetita_mcu_cpu} -ffunction-sections -fdata-sections -ffp-contract=off")
set(CMAKE_C_FLAGS_INIT "${_repetita_mcu_common}")
set(CMAKE_CXX_FLAGS_INIT
  "${_repetita_mcu_common} -fno-exceptions -fno-rtti -fno-threadsafe-statics")
set(CMAKE_ASM_FLAGS_INIT "${_repetita_mcu_cpu}")
# newlib-nano, unused sections dropped. The startup code, the linker script and the
# no-heap guard are added per image by firmware/mcu (repetita_mcu_image()).
set(CMAKE_EXE_LINKER_FLAGS_INIT "--specs=nano.specs -Wl,--gc-sections")

# Libraries and headers of the target come from the toolchain's sysroot only...
set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# ...except CMake packages: Eigen 3.4 is header-only and architecture-independent, and
# its package config lives on the host (/usr/share/eigen3/cmake). Its include directory
# (/usr/include/eigen3) holds only Eigen, so no host libc header can leak in.
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# ctest runs target images in QEMU's model of the STM32F405 board (Netduino Plus 2).
# Semihosting carries output and the exit status (SYS_EXIT_EXTENDED) back to ctest.
# `-kernel` comes last: CMake appends the image path, and any test arguments after it
# are QEMU options (e.g. `-append "args"`, which the image reads via SYS_GET_CMDLINE,
# or `-icount ...`).
find_program(REPETITA_QEMU_ARM qemu-system-arm REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR
  "${REPETITA_QEMU_ARM};-M;netduinoplus2;-nographic;-monitor;none;-serial;none;-semihosting-config;enable=on,target=native;-kernel")
