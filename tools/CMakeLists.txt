# The softvk command-line program.
find_package(CLI11 REQUIRED)
add_executable(softvk softvk.cpp)
target_link_libraries(softvk PRIVATE softvk_bench softvk_conformance softvk_scene softvk_icd CLI11::CLI11)
softvk_configure_target(softvk)
target_compile_definitions(softvk PRIVATE SOFTVK_EXPECTED_DIFFS="${PROJECT_SOURCE_DIR}/conformance/expected_diffs.txt")
install(TARGETS softvk RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
