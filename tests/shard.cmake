# quadcopter experiment --shard / experiment-merge (tests/shard/test_shard.sh): the merged summary
# equals the unsharded run's byte for byte.
if(RCAC_BUILD_EXAMPLES)
  add_test(NAME experiment_shard:merge_equals_unsharded
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shard/test_shard.sh $<TARGET_FILE:quadcopter>)
  set_tests_properties(experiment_shard:merge_equals_unsharded PROPERTIES TIMEOUT 300)
endif()
