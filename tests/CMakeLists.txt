# GoogleTest suites, mirroring the source folders.
find_package(GTest REQUIRED)
include(GoogleTest)

# softvk_add_test(NAME SOURCES ... [LIBS ...]): one executable, its tests discovered by ctest.
function(softvk_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE softvk_icd softvk_shaders softvk_scene GTest::gtest_main ${ARG_LIBS})
  softvk_configure_target(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

softvk_add_test(pipeline_tests SOURCES
  pipeline/blend_test.cpp
  pipeline/clipper_test.cpp
  pipeline/depth_stencil_test.cpp
  pipeline/format_test.cpp
  pipeline/primitive_assembly_test.cpp
  pipeline/rasterizer_test.cpp
  pipeline/sampler_test.cpp)

softvk_add_test(scene_tests SOURCES
  scene/ply_test.cpp
  scene/render_test.cpp)
target_compile_definitions(scene_tests PRIVATE SOFTVK_SHARED_DATA="${SOFTVK_SHARED_DATA}")

softvk_add_test(shaders_tests SOURCES
  shaders/basic_test.cpp
  shaders/shading_test.cpp)

softvk_add_test(icd_tests SOURCES
  icd/command_buffer_test.cpp
  icd/render_test.cpp
  icd/resources_test.cpp)

# The examples run and write their PNGs.
foreach(example triangle render_to_texture)
  add_test(NAME example_${example}
           COMMAND example_${example} ${CMAKE_CURRENT_BINARY_DIR}/example_${example}.png)
  set_tests_properties(example_${example} PROPERTIES PASS_REGULAR_EXPRESSION "wrote")
endforeach()

# find_package(softvk) from a separate project against the installed tree.
# Sanitizer builds are skipped: their libraries need the sanitizer runtime in
# every consumer, which the plain consumer project does not link.
if(SOFTVK_SANITIZE STREQUAL "")
  add_test(NAME install_consumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)
endif()
