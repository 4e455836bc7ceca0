file(REMOVE_RECURSE ${SCRATCH})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()
# Configure rcac alone (no tests/examples/benchmarks: it is not the top-level project of the
# consumer, but here it is, so switch them off explicitly), install, build the consumer.
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${SCRATCH}/build -DRCAC_BUILD_TESTS=OFF -DRCAC_BUILD_EXAMPLES=OFF
    -DRCAC_BUILD_BENCHMARKS=OFF -DCMAKE_INSTALL_PREFIX=${SCRATCH}/prefix)
run(${CMAKE_COMMAND} --install ${SCRATCH}/build)
run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${SCRATCH}/consumer -DCMAKE_PREFIX_PATH=${SCRATCH}/prefix
    -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${SCRATCH}/consumer)
run(${SCRATCH}/consumer/consumer)
message(STATUS "consumer built against ${SCRATCH}/prefix and ran")
