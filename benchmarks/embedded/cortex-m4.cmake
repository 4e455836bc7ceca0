# Toolchain file: cortex-m4, bare metal (shared settings: arm-none-eabi.cmake).
#   cmake -S benchmarks/embedded -B build-m4 -DCMAKE_TOOLCHAIN_FILE=benchmarks/embedded/cortex-m4.cmake
set(RCAC_ARM_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
set(CMAKE_EXE_LINKER_FLAGS_INIT "${RCAC_ARM_CPU_FLAGS}")

# How run_embedded.sh runs the image, and what the harness measures on this core.
set(RCAC_TARGET_NAME cortex-m4)
set(RCAC_QEMU_MACHINE mps2-an386)
set(RCAC_QEMU_CPU cortex-m4)
set(RCAC_BENCH_DOUBLE OFF)  # double is hardware on the M7 (fpv5-d16), software on the M4F
