# ctest driver: install the build tree into a scratch prefix, then configure, build and run
# tests/install_consumer against it. Arguments: SOURCE_DIR, BUILD_DIR, GENERATOR, PREFIX_PATH.
set(work ${BUILD_DIR}/install_consumer_test)
file(REMOVE_RECURSE ${work})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "failed (${status}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${work}/prefix)
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install_consumer -B ${work}/build -G ${GENERATOR}
    "-DCMAKE_PREFIX_PATH=${work}/prefix;${PREFIX_PATH}" -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${work}/build)
run(${work}/build/consumer)
