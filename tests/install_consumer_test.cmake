# ctest driver: install limbus into a scratch prefix, build tests/consumer
# against it with find_package(limbus), and run it.
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "install_consumer_test: ${var} not set")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK_DIR}")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/consumer" -B "${WORK_DIR}/build"
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run("${WORK_DIR}/build/consumer")

# The example plugin, the template to copy, built out of tree against the
# installed package; the installed limbus loads it from $LIMBUS_PLUGIN_PATH.
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/plugins/example" -B "${WORK_DIR}/plugin"
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build "${WORK_DIR}/plugin")
execute_process(COMMAND ${CMAKE_COMMAND} -E env LIMBUS_PLUGIN_PATH=${WORK_DIR}/plugin "${WORK_DIR}/prefix/bin/limbus" plugins
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "example 1.0 \\(ABI 1\\) [^\n]*/plugin/limbus_example_plugin.so: example.limb-ticks")
  message(FATAL_ERROR "the installed limbus did not load the out-of-tree example plugin (${rc}):\n${out}\n${err}")
endif()
message(STATUS "${out}")
