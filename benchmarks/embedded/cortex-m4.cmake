# Toolchain file: cortex-m4, bare metal, Debian's gcc-arm-none-eabi (scripts/deps.sh embedded).
#   cmake -S benchmarks/embedded -B build-m4 -DCMAKE_TOOLCHAIN_FILE=benchmarks/embedded/cortex-m4.cmake
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)

set(RCAC_ARM_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
# The issue's flags: -O2 (never -Os with Eigen), no exceptions, no RTTI, NDEBUG (Eigen's asserts off).
set(RCAC_ARM_OPT_FLAGS "-O2 -fno-exceptions -fno-rtti -DNDEBUG")
set(CMAKE_C_FLAGS_INIT "${RCAC_ARM_CPU_FLAGS} ${RCAC_ARM_OPT_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${RCAC_ARM_CPU_FLAGS} ${RCAC_ARM_OPT_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${RCAC_ARM_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${RCAC_ARM_CPU_FLAGS}")

# How run_embedded.sh runs the image, and what the harness measures on this core.
set(RCAC_TARGET_NAME cortex-m4)
set(RCAC_QEMU_MACHINE mps2-an386)
set(RCAC_QEMU_CPU cortex-m4)
set(RCAC_BENCH_DOUBLE OFF)  # double is hardware on the M7 (fpv5-d16), software on the M4F
