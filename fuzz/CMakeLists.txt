# The command-stream interpreter is a library in every build: the
# command-stream fuzzer runs it, and tests/icd/command_stream_test.cpp replays
# the inputs it found and a fixed set of random streams.
add_library(softvk_command_stream STATIC command_stream.cpp)
target_include_directories(softvk_command_stream PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(softvk_command_stream PUBLIC softvk_icd softvk_shaders)
softvk_configure_target(softvk_command_stream)

# libFuzzer targets (clang; the `fuzz` preset, scripts/fuzz). Everything in
# the fuzz build is compiled with -fsanitize=fuzzer-no-link,address,undefined
# (cmake/SoftvkOptions.cmake, SOFTVK_SANITIZE=fuzzer); the targets link the
# fuzzer's main.
if(SOFTVK_BUILD_FUZZERS)
  foreach(target ply scene texture api render)
    add_executable(softvk_fuzz_${target} ${target}_fuzzer.cpp)
    target_link_libraries(softvk_fuzz_${target} PRIVATE softvk_scene softvk_command_stream)
    target_link_options(softvk_fuzz_${target} PRIVATE -fsanitize=fuzzer)
    softvk_configure_target(softvk_fuzz_${target})
  endforeach()
  find_package(nlohmann_json REQUIRED)
  target_link_libraries(softvk_fuzz_render PRIVATE nlohmann_json::nlohmann_json)
endif()
