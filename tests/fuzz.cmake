# The fuzz targets of tests/fuzz (scripts/fuzz.sh runs them under libFuzzer with clang). Here each is
# built by the normal compiler with a small driver that replays the committed corpus and every input
# that once failed (tests/fuzz/regressions/<target>), as CTest tests.
set(RCAC_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
foreach(target updater maps replay)
  if(target STREQUAL "replay" AND NOT RCAC_BUILD_EXAMPLES)
    continue()
  endif()
  add_executable(test_fuzz_${target} ${RCAC_FUZZ_DIR}/fuzz_${target}.cpp ${RCAC_FUZZ_DIR}/replay_main.cpp)
  # All three drive core code only (the updater, the maps, rcac-replay's parser and updater).
  target_link_libraries(test_fuzz_${target} PRIVATE rcac::core rcac_warnings)
  target_include_directories(test_fuzz_${target} PRIVATE ${RCAC_FUZZ_DIR} ${PROJECT_SOURCE_DIR}/examples)
  add_test(NAME fuzz_corpus:${target}
           COMMAND test_fuzz_${target} ${RCAC_FUZZ_DIR}/corpus/${target} ${RCAC_FUZZ_DIR}/regressions/${target})
  set_tests_properties(fuzz_corpus:${target} PROPERTIES TIMEOUT 300)
endforeach()
