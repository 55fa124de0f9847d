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

softvk_add_test(icd_tests SOURCES
  icd/command_buffer_test.cpp
  icd/render_test.cpp
  icd/resources_test.cpp)
