# softvk_bench: `softvk bench`, the benchmark scenes on softvk and lavapipe.
add_library(softvk_bench src/bench.cpp)
target_include_directories(softvk_bench PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(nlohmann_json REQUIRED)
target_link_libraries(softvk_bench PUBLIC softvk_pipeline PRIVATE softvk_conformance softvk_scene nlohmann_json::nlohmann_json)
target_compile_definitions(softvk_bench PRIVATE SOFTVK_BENCH_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/scenes")
softvk_configure_target(softvk_bench)

# Google Benchmark microbenchmarks of the stages.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(softvk_microbench micro/stages.cpp)
  target_link_libraries(softvk_microbench PRIVATE softvk_bench softvk_scene softvk_shaders softvk_pipeline softvk_icd benchmark::benchmark)
  softvk_configure_target(softvk_microbench)
else()
  message(STATUS "Google Benchmark not found: softvk_microbench is not built (scripts/install-deps installs libbenchmark-dev)")
endif()
