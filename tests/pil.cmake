# Processor in the loop (scripts/pil.sh --short; docs/benchmarks.md "Processor in the loop"): 3 s
# of the mission, fixed gains and adaptive, the float autopilot on the Cortex-M7 under QEMU, tick
# by tick against the host's; pil_report.py --check fails unless every tick was counted, the
# replayed worst tick repeats its count and command, the commands agree with the host's as stated
# and J_r, J_omega agree. Skipped (exit 77) without qemu-system-arm or arm-none-eabi-g++
# (scripts/deps.sh embedded). About 45 s on 2 cores from a clean build folder, most of it compiling the
# two images; 13 s once they are built.
if(RCAC_BUILD_EXAMPLES)
  add_test(NAME pil:short
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/pil.sh ${CMAKE_CURRENT_BINARY_DIR}/pil-short --short
                   --program $<TARGET_FILE:quadcopter>)
  set_tests_properties(pil:short PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                       ENVIRONMENT "BUILD_PREFIX=${CMAKE_CURRENT_BINARY_DIR}/pil-;JOBS=1")
endif()
