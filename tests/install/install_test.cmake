# Installs the built tree into a scratch prefix, then configures, builds and
# runs tests/install/consumer against it with find_package(softvk), and
# compares its demo images with the in-tree CLI's, byte for byte.
# Variables: BUILD_DIR, SOURCE_DIR, WORK_DIR, CLI (the in-tree softvk).
file(REMOVE_RECURSE "${WORK_DIR}")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix"
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/install/consumer" -B "${WORK_DIR}/build" -G Ninja
                        "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix" -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer against the installed softvk failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${WORK_DIR}/build" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer failed (${rc})")
endif()
execute_process(COMMAND "${WORK_DIR}/build/consumer" "${WORK_DIR}/demo" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer ran but failed (${rc})")
endif()
execute_process(COMMAND "${CLI}" render -o "${WORK_DIR}/demo-tree.png" RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "softvk render of the demo failed (${rc})")
endif()
foreach(entry avx512 avx2)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${WORK_DIR}/demo-${entry}.png" "${WORK_DIR}/demo-tree.png" RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the consumer's demo (${entry} fragment entries) differs from the in-tree CLI's")
  endif()
endforeach()
message(STATUS "the consumer's demo images equal the in-tree CLI's")
