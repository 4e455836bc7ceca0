# scripts/tune.py under test (tests/tune/test_tune.py, one CTest test per case): resuming a study,
# a SIGKILLed worker, re-flying the best trial, two local workers, a crash scored as failed, the
# search space checked against the program's schema, two local workers SIGKILLed (a failed
# search), Ctrl-C during a search. Runs
# Debian's python3 (where python3-optuna is; scripts/deps.sh tune, called by scripts/test.sh). The
# cases share no files (each its own temporary study) and each flies a few dozen short flights.
if(RCAC_BUILD_EXAMPLES)
  foreach(case resume kill refly workers crash space killworkers interrupt)
    add_test(NAME tune:${case}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tune/test_tune.py ${case}
                     --program $<TARGET_FILE:quadcopter>)
    set_tests_properties(tune:${case} PROPERTIES TIMEOUT 180)
  endforeach()
endif()
