# libFuzzer targets (clang; the `fuzz` preset, scripts/fuzz). Everything in
# the fuzz build is compiled with -fsanitize=fuzzer-no-link,address,undefined
# (cmake/SoftvkOptions.cmake, SOFTVK_SANITIZE=fuzzer); the targets link the
# fuzzer's main.
foreach(target ply scene texture)
  add_executable(softvk_fuzz_${target} ${target}_fuzzer.cpp)
  target_link_libraries(softvk_fuzz_${target} PRIVATE softvk_scene)
  target_link_options(softvk_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  softvk_configure_target(softvk_fuzz_${target})
endforeach()
