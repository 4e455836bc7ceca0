# Shared part of the Cortex-M toolchain files: bare metal, Debian's gcc-arm-none-eabi
# (scripts/deps.sh embedded). The including file sets RCAC_ARM_CPU_FLAGS first.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)

# The issue's flags: -O2 (never -Os with Eigen), no exceptions, no RTTI, NDEBUG (Eigen's asserts off).
set(RCAC_ARM_OPT_FLAGS "-O2 -fno-exceptions -fno-rtti -DNDEBUG")
# profile.sh builds with debug information (same code) to map executed addresses to source lines.
if(DEFINED ENV{RCAC_ARM_DEBUG_INFO})
  string(APPEND RCAC_ARM_OPT_FLAGS " -g")
endif()
set(CMAKE_C_FLAGS_INIT "${RCAC_ARM_CPU_FLAGS} ${RCAC_ARM_OPT_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${RCAC_ARM_CPU_FLAGS} ${RCAC_ARM_OPT_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${RCAC_ARM_CPU_FLAGS}")
