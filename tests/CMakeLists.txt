# GoogleTest suites, mirroring the source folders.
find_package(GTest REQUIRED)
include(GoogleTest)

# softvk_add_test(NAME SOURCES ... [LIBS ...]): one executable, its tests discovered by ctest.
function(softvk_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  # conformance/include: the header-only blend oracle shared with the double reference.
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/conformance/include)
  target_link_libraries(${name} PRIVATE softvk_icd softvk_shaders softvk_scene GTest::gtest_main ${ARG_LIBS})
  softvk_configure_target(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

softvk_add_test(pipeline_tests SOURCES
  pipeline/blend_test.cpp
  pipeline/clipper_test.cpp
  pipeline/depth_stencil_test.cpp
  pipeline/format_test.cpp
  pipeline/math_test.cpp
  pipeline/primitive_assembly_test.cpp
  pipeline/rasterizer_test.cpp
  pipeline/sampler_test.cpp
  pipeline/threads_test.cpp
  pipeline/vertex_fetch_test.cpp)

softvk_add_test(scene_tests SOURCES
  scene/ply_test.cpp
  scene/render_test.cpp
  scene/texture_test.cpp
  scene/files_test.cpp
  scene/image_checks_test.cpp
  scene/fuzz_regression_test.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
target_link_libraries(scene_tests PRIVATE PkgConfig::STB)  # the HDR decoder is checked against stb's
target_compile_definitions(scene_tests PRIVATE SOFTVK_SHARED_DATA="${SOFTVK_SHARED_DATA}"
                           SOFTVK_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz-regressions")

# Its own executable: it replaces the global operator new to count
# allocations. Not in the sanitizer builds: their runtimes replace operator
# new themselves (ASan then reports the mix as alloc-dealloc mismatches).
if(SOFTVK_SANITIZE STREQUAL "")
  softvk_add_test(allocation_tests SOURCES scene/allocation_test.cpp)
  target_compile_definitions(allocation_tests PRIVATE SOFTVK_BENCH_SCENES="${PROJECT_SOURCE_DIR}/bench/scenes")
endif()

softvk_add_test(shaders_tests SOURCES
  shaders/basic_test.cpp
  shaders/shading_test.cpp
  shaders/testing_kit_test.cpp)

softvk_add_test(icd_tests SOURCES
  icd/command_buffer_test.cpp
  icd/hard_cases_test.cpp
  icd/render_test.cpp
  icd/resources_test.cpp
  icd/command_stream_test.cpp
  icd/load_test.cpp
  icd/api_shape_test.cpp)
target_link_libraries(icd_tests PRIVATE softvk_command_stream)
target_compile_definitions(icd_tests PRIVATE SOFTVK_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz-regressions")

# Compile-fail tests: what a shader's types get wrong is refused at compile
# time with a diagnostic that names the rule, by GCC and by Clang if present.
find_program(SOFTVK_CLANGXX NAMES clang++ clang++-14)
set(compile_fail_compilers ${CMAKE_CXX_COMPILER})
if(SOFTVK_CLANGXX AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  list(APPEND compile_fail_compilers ${SOFTVK_CLANGXX})
endif()
list(JOIN compile_fail_compilers "|" compile_fail_compilers)
add_test(NAME compile_fail_varyings_hold_only_t
         COMMAND ${CMAKE_COMMAND} "-DCOMPILERS=${compile_fail_compilers}"
                 -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/compile-fail/varyings_hold_only_t.cpp
                 "-DINCLUDES=$<JOIN:$<TARGET_PROPERTY:icd_tests,INCLUDE_DIRECTORIES>,|>" -DEXPECT=VaryingsHoldOnlyT
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/compile-fail/check.cmake)

# softvk view without a display: its camera, and the window driven by a script.
softvk_add_test(viewer_tests SOURCES viewer/orbit_camera_test.cpp LIBS softvk_viewer_camera)
# Release builds only: SDL's own allocations at exit would be reported by
# LeakSanitizer in the sanitizer builds.
if(SOFTVK_HAVE_VIEWER AND SOFTVK_SANITIZE STREQUAL "")
  add_test(NAME view_scripted_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/view_script.sh $<TARGET_FILE:softvk>
                                            ${CMAKE_CURRENT_BINARY_DIR}/view-script)
  set_tests_properties(view_scripted_input PROPERTIES TIMEOUT 300)
endif()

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
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer -DCLI=$<TARGET_FILE:softvk>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)
endif()

# The softvk command as a user runs it.
set(cli $<TARGET_FILE:softvk>)
add_test(NAME cli_render_demo COMMAND ${cli} render --size 320x240 -o ${CMAKE_CURRENT_BINARY_DIR}/cli_demo.png)
set_tests_properties(cli_render_demo PROPERTIES PASS_REGULAR_EXPRESSION "wrote .*cli_demo.png \\(320x240")
foreach(mode wireframe hidden-line constant flat gouraud phong cel)
  add_test(NAME cli_render_bunny_${mode}
           COMMAND ${cli} render ${SOFTVK_SHARED_DATA}/meshes/stanford_bunny/bun_zipper.ply --mode ${mode} --size 200x200
                   -o ${CMAKE_CURRENT_BINARY_DIR}/cli_bunny_${mode}.png --depth ${CMAKE_CURRENT_BINARY_DIR}/cli_bunny_${mode}.pfm)
  set_tests_properties(cli_render_bunny_${mode} PROPERTIES PASS_REGULAR_EXPRESSION "69451 triangles")
endforeach()
add_test(NAME cli_info COMMAND ${cli} info)
set_tests_properties(cli_info PROPERTIES PASS_REGULAR_EXPRESSION "subPixelPrecisionBits +8")
add_test(NAME cli_version COMMAND ${cli} --version)
set_tests_properties(cli_version PROPERTIES PASS_REGULAR_EXPRESSION "^softvk ${PROJECT_VERSION}")
add_test(NAME cli_unknown_command COMMAND ${cli} rendr)
set_tests_properties(cli_unknown_command PROPERTIES PASS_REGULAR_EXPRESSION "unknown command 'rendr' \\(commands: render")
add_test(NAME cli_help COMMAND ${cli} render --help)
set_tests_properties(cli_help PROPERTIES PASS_REGULAR_EXPRESSION "--threads")
add_test(NAME cli_bad_scene COMMAND ${cli} render ${CMAKE_CURRENT_SOURCE_DIR}/tools/bad_scene.json -o ${CMAKE_CURRENT_BINARY_DIR}/bad.png)
set_tests_properties(cli_bad_scene PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_bad_scene_message COMMAND ${cli} render ${CMAKE_CURRENT_SOURCE_DIR}/tools/bad_scene.json -o ${CMAKE_CURRENT_BINARY_DIR}/bad.png)
set_tests_properties(cli_bad_scene_message PROPERTIES PASS_REGULAR_EXPRESSION "objects\\[0\\]\\.material\\.shinyness: unknown field")
add_test(NAME cli_write_fails COMMAND ${cli} render --size 64x64 -o /dev/full)
set_tests_properties(cli_write_fails PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_write_fails_message COMMAND ${cli} render --size 64x64 -o /dev/full)
set_tests_properties(cli_write_fails_message PROPERTIES PASS_REGULAR_EXPRESSION "/dev/full: write failed after 0 of [0-9]+ bytes: No space left on device")
add_test(NAME cli_ply_warning COMMAND ${cli} render --size 64x64 ${CMAKE_CURRENT_SOURCE_DIR}/tools/garbage_header_line.ply -o ${CMAKE_CURRENT_BINARY_DIR}/warn.png)
set_tests_properties(cli_ply_warning PROPERTIES PASS_REGULAR_EXPRESSION "warning: objects\\[0\\]\\.mesh\\.file: [^\n]*garbage_header_line\\.ply: line 7: unknown header line")
add_test(NAME cli_missing_mesh COMMAND ${cli} render ${CMAKE_CURRENT_SOURCE_DIR}/tools/missing_mesh.json -o ${CMAKE_CURRENT_BINARY_DIR}/bad.png)
set_tests_properties(cli_missing_mesh PROPERTIES PASS_REGULAR_EXPRESSION "objects\\[1\\]\\.mesh\\.file: [^\n]*no-such-mesh\\.ply: cannot open: No such file or directory")
add_test(NAME cli_timeout COMMAND ${cli} render --size 2048x2048 --threads 1 --timeout 0.001 -o ${CMAKE_CURRENT_BINARY_DIR}/timeout.png)
set_tests_properties(cli_timeout PROPERTIES PASS_REGULAR_EXPRESSION "ran over (DeviceCreateInfo::submitTimeoutMs \\(1 ms\\)|the time limit of 1 ms).*--timeout")
add_test(NAME cli_memory_limit COMMAND ${cli} render --memory-limit 8M -o ${CMAKE_CURRENT_BINARY_DIR}/memory.png)
set_tests_properties(cli_memory_limit PROPERTIES PASS_REGULAR_EXPRESSION "exceeds the device memory budget .*--memory-limit")
add_test(NAME cli_sandbox COMMAND ${cli} render --sandbox ${CMAKE_CURRENT_SOURCE_DIR}/tools/sandbox_escape.json -o ${CMAKE_CURRENT_BINARY_DIR}/bad.png)
set_tests_properties(cli_sandbox PROPERTIES PASS_REGULAR_EXPRESSION "objects\\[0\\]\\.mesh\\.file: '/etc/passwd' is outside the scene's folder")
add_test(NAME cli_bad_mode COMMAND ${cli} render --mode toon -o ${CMAKE_CURRENT_BINARY_DIR}/bad.png)
set_tests_properties(cli_bad_mode PROPERTIES PASS_REGULAR_EXPRESSION "unknown mode 'toon'")
add_test(NAME cli_malformed_ply COMMAND ${cli} render ${SOFTVK_SHARED_DATA}/malformed/pytinybvh/sneks.ply -o ${CMAKE_CURRENT_BINARY_DIR}/bad.png)
set_tests_properties(cli_malformed_ply PROPERTIES PASS_REGULAR_EXPRESSION "Git LFS pointer")

# Conformance against lavapipe (needs mesa-vulkan-drivers; fails saying so
# when it is missing). Release builds only: lavapipe's LLVM JIT is not
# instrumented, so its behaviour under ASan/TSan says nothing about softvk.
if(SOFTVK_SANITIZE STREQUAL "")
  softvk_add_test(conformance_tests SOURCES conformance/conformance_test.cpp conformance/accuracy_test.cpp conformance/oracle_test.cpp
                  LIBS softvk_conformance)
  target_compile_definitions(conformance_tests PRIVATE SOFTVK_SHARED_DATA="${SOFTVK_SHARED_DATA}"
                             SOFTVK_CONFORMANCE_REPORT_DIR="${CMAKE_CURRENT_BINARY_DIR}/conformance-report"
                             SOFTVK_EXPECTED_DIFFS="${PROJECT_SOURCE_DIR}/conformance/expected_diffs.txt"
                             SOFTVK_CONFORMANCE_SCENES="${PROJECT_SOURCE_DIR}/conformance/scenes")
endif()

# softvk compare's exit status: 0 within tolerance (alpha_stack within its
# own), 1 outside (a limit printed as given), 2 an input error.
if(SOFTVK_SANITIZE STREQUAL "")
  set(alpha ${PROJECT_SOURCE_DIR}/conformance/scenes/alpha_stack.json)
  set(report ${CMAKE_CURRENT_BINARY_DIR}/compare-exit)
  add_test(NAME conformance_report_in_browser
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/report_in_browser.sh ${cli} ${PROJECT_SOURCE_DIR}/conformance/scenes
                   ${CMAKE_CURRENT_BINARY_DIR}/report-in-browser)
  set_tests_properties(conformance_report_in_browser PROPERTIES TIMEOUT 300)
  add_test(NAME cli_compare_own_tolerance COMMAND ${cli} compare ${alpha} --report ${report}-own)
  set_tests_properties(cli_compare_own_tolerance PROPERTIES PASS_REGULAR_EXPRESSION "limit 99%\\).*the scene's own tolerance: lavapipe blends in 8 bits")
  add_test(NAME cli_compare_exit_status
           COMMAND sh -c "\"$0\" compare \"$1\" --report \"$2\" >/dev/null 2>&1; [ $? -eq 0 ] || exit 10
                          \"$0\" compare \"$1\" --report \"$2\" --min-within-1lsb 0.99999 2>&1 | grep -q 'limit 99.999%)' || exit 11
                          \"$0\" compare \"$1\" --report \"$2\" --min-within-1lsb 0.99999 >/dev/null 2>&1; [ $? -eq 1 ] || exit 12
                          \"$0\" compare no-such-scene.json --report \"$2\" >/dev/null 2>&1; [ $? -eq 2 ] || exit 13
                          \"$0\" compare --help | grep -q 'Exit status: 0' || exit 14"
                  ${cli} ${alpha} ${report})
endif()

# softvk bench in smoke mode: one frame per scene on both drivers, so the# softvk bench in smoke mode: one frame per scene on both drivers, so the
# benchmark command keeps working. Timings are printed, never asserted; the
# test fails if a scene cannot be rendered by either driver or compared.
if(SOFTVK_SANITIZE STREQUAL "")
  add_test(NAME bench_smoke COMMAND ${cli} bench --smoke --no-reference --out ${CMAKE_CURRENT_BINARY_DIR}/bench-smoke)
  set_tests_properties(bench_smoke PROPERTIES TIMEOUT 900 FAIL_REGULAR_EXPRESSION "FAILED")
  add_test(NAME bench_smoke_says_so
           COMMAND ${cli} bench --smoke --no-reference --out ${CMAKE_CURRENT_BINARY_DIR}/bench-smoke-one ${PROJECT_SOURCE_DIR}/bench/scenes/alpha-16.json)
  set_tests_properties(bench_smoke_says_so PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "1 scene, 2 threads, 1 round of .*SMOKE RUN")
  # A scene that writes no depth (alpha-16's blended layers) has its error
  # against the reference counted where the reference drew: numbers, not
  # the "0 / 0" of no compared pixel. († marks a row whose CPU speed probe
  # saw a slow CPU, as the tests running beside it make likely.)
  add_test(NAME bench_error_without_depth
           COMMAND ${cli} bench --smoke --out ${CMAKE_CURRENT_BINARY_DIR}/bench-no-depth ${PROJECT_SOURCE_DIR}/bench/scenes/alpha-16.json)
  set_tests_properties(bench_error_without_depth PROPERTIES TIMEOUT 300 FAIL_REGULAR_EXPRESSION "FAILED| 0 / 0 |not measured"
                       PASS_REGULAR_EXPRESSION "\\| alpha-16( †)? \\|.*\\| [0-9][0-9.e+-]* / [0-9][0-9.e+-]* \\|")
endif()

