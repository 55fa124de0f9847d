# softvk_pipeline: the fixed-function stages and the shader interface.
add_library(softvk_pipeline
  src/back_end.cpp
  src/blend.cpp
  src/clipper.cpp
  src/depth_stencil.cpp
  src/draw.cpp
  src/format.cpp
  src/front_end.cpp
  src/mutation.cpp
  src/output_merger.cpp
  src/primitive_assembly.cpp
  src/rasterizer.cpp
  src/sampler.cpp
  src/setup.cpp
  src/slots.cpp
  src/threads.cpp
  src/tile_targets.cpp
  src/vertex_fetch.cpp)
add_library(softvk::pipeline ALIAS softvk_pipeline)
target_include_directories(softvk_pipeline PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(softvk_pipeline PUBLIC cxx_std_20)
target_link_libraries(softvk_pipeline PUBLIC Vulkan::Headers Threads::Threads)
set_target_properties(softvk_pipeline PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME pipeline)
if(SOFTVK_MUTANTS)
  target_compile_definitions(softvk_pipeline PUBLIC SOFTVK_MUTANTS=1)
endif()
softvk_configure_target(softvk_pipeline)
# What a consumer's own files need to match the library: the functors and
# the fragment back end are compiled there (device.hpp includes
# program.hpp), so they take the library's ISA (the lane types' vector
# arguments keep one ABI) and no contraction (the same images as in-tree).
target_compile_options(softvk_pipeline INTERFACE $<INSTALL_INTERFACE:-ffp-contract=off>)
if(NOT SOFTVK_ARCH STREQUAL "")
  target_compile_options(softvk_pipeline INTERFACE $<INSTALL_INTERFACE:-march=${SOFTVK_ARCH}>)
elseif(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(softvk_pipeline INTERFACE $<INSTALL_INTERFACE:-Wno-psabi>)
endif()
softvk_optimize_hot(softvk_pipeline)
