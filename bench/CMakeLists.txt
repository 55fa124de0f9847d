# softvk_bench: `softvk bench`, the benchmark scenes on softvk and lavapipe.

# The lean calibration pairs (bench/glsl) -> SPIR-V, each validated.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_program(SPIRV_VAL spirv-val REQUIRED)
set(lean_dir ${CMAKE_CURRENT_SOURCE_DIR}/glsl)
file(GLOB lean_sources CONFIGURE_DEPENDS ${lean_dir}/*.vert ${lean_dir}/*.frag)
file(GLOB lean_includes CONFIGURE_DEPENDS ${lean_dir}/*.glsl ${PROJECT_SOURCE_DIR}/shaders/glsl/*.glsl)
set(lean_spirv "")
foreach(src IN LISTS lean_sources)
  get_filename_component(name ${src} NAME)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/spirv/${name}.spv)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/spirv
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.3 -I${lean_dir} -I${PROJECT_SOURCE_DIR}/shaders/glsl -o ${out} ${src}
    COMMAND ${SPIRV_VAL} --target-env vulkan1.3 ${out}
    DEPENDS ${src} ${lean_includes}
    COMMENT "Lean pair ${name} -> SPIR-V (validated)" VERBATIM)
  list(APPEND lean_spirv ${out})
endforeach()
set(lean_cpp ${CMAKE_CURRENT_BINARY_DIR}/lean_modules.cpp)
add_custom_command(OUTPUT ${lean_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${lean_cpp} "-DINPUTS=${lean_spirv}" -DNAMESPACE=softvk::bench -DHEADER=lean.hpp
          -DFUNCTION=leanSpirvModule -P ${PROJECT_SOURCE_DIR}/cmake/EmbedSpirv.cmake
  DEPENDS ${lean_spirv} ${PROJECT_SOURCE_DIR}/cmake/EmbedSpirv.cmake
  COMMENT "Embedding the lean pairs' SPIR-V" VERBATIM)

add_library(softvk_bench src/bench.cpp src/lean.cpp ${lean_cpp})
target_include_directories(softvk_bench PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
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
