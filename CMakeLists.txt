cmake_minimum_required(VERSION 3.25)
project(softvk VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "A software GPU: a Vulkan-like driver layer that rasterizes on the CPU")

option(SOFTVK_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SOFTVK_BUILD_EXAMPLES "Build the examples" ON)
option(SOFTVK_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" ON)
set(SOFTVK_SHARED_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real-world test data (meshes, malformed files, textures); the tests need it")
set(SOFTVK_SANITIZE "" CACHE STRING "Sanitizers: empty, address (ASan+UBSan), thread (TSan) or fuzzer (libFuzzer+ASan+UBSan, clang)")
option(SOFTVK_MUTANTS "Compile the planted bugs of mutation testing, switched on by SOFTVK_MUTANT (scripts/mutate)" OFF)
option(SOFTVK_BUILD_FUZZERS "Build the libFuzzer targets (needs clang and SOFTVK_SANITIZE=fuzzer)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(SoftvkOptions)
include(GNUInstallDirs)

find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED COMPONENTS)   # only Vulkan::Headers is used by the core

add_subdirectory(pipeline)
add_subdirectory(icd)
add_subdirectory(shaders)
add_subdirectory(scene)
add_subdirectory(conformance)
add_subdirectory(bench)
add_subdirectory(viewer)
add_subdirectory(tools)

add_subdirectory(fuzz)   # the command-stream library always; the fuzz targets with SOFTVK_BUILD_FUZZERS

if(SOFTVK_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(SOFTVK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(SoftvkInstall)
