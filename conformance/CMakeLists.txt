# softvk_conformance: the lavapipe driver, image comparison and reports.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_program(SPIRV_VAL spirv-val REQUIRED)
find_package(Vulkan REQUIRED)

# GLSL twins -> SPIR-V, each validated; a shader error fails the build.
set(glsl_dir ${PROJECT_SOURCE_DIR}/shaders/glsl)
set(glsl_defines "")
if(SOFTVK_MUTANTS)
  set(glsl_defines -DSOFTVK_MUTANTS)
endif()
file(GLOB glsl_sources CONFIGURE_DEPENDS ${glsl_dir}/*.vert ${glsl_dir}/*.frag)
file(GLOB glsl_includes CONFIGURE_DEPENDS ${glsl_dir}/*.glsl)
set(spirv_files "")
# Each twin three ways (shaders/glsl/common.glsl): as written, "+u" without
# the texture stages' varyings, "+uc" without the vertex colour either.
foreach(src IN LISTS glsl_sources)
  get_filename_component(name ${src} NAME)
  foreach(variant "" "+u" "+uc")
    set(variant_defines "")
    if(variant STREQUAL "+u")
      set(variant_defines -DSOFTVK_UNTEXTURED)
    elseif(variant STREQUAL "+uc")
      set(variant_defines -DSOFTVK_UNTEXTURED -DSOFTVK_NO_VERTEX_COLORS)
    endif()
    set(out ${CMAKE_CURRENT_BINARY_DIR}/spirv/${name}${variant}.spv)
    add_custom_command(OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/spirv
      COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.3 -I${glsl_dir} ${glsl_defines} ${variant_defines} -o ${out} ${src}
      COMMAND ${SPIRV_VAL} --target-env vulkan1.3 ${out}
      DEPENDS ${src} ${glsl_includes}
      COMMENT "GLSL twin ${name}${variant} -> SPIR-V (validated)" VERBATIM)
    list(APPEND spirv_files ${out})
  endforeach()
endforeach()
set(spirv_cpp ${CMAKE_CURRENT_BINARY_DIR}/spirv_modules.cpp)
add_custom_command(OUTPUT ${spirv_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${spirv_cpp} "-DINPUTS=${spirv_files}" -P ${PROJECT_SOURCE_DIR}/cmake/EmbedSpirv.cmake
  DEPENDS ${spirv_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedSpirv.cmake
  COMMENT "Embedding SPIR-V modules" VERBATIM)

# The docs the report cites, shipped inside it.
set(shipped_docs ${PROJECT_SOURCE_DIR}/docs/lavapipe-rules.md ${PROJECT_SOURCE_DIR}/docs/shading.md
                 ${PROJECT_SOURCE_DIR}/docs/accuracy.md)
set(docs_cpp ${CMAKE_CURRENT_BINARY_DIR}/shipped_docs.cpp)
add_custom_command(OUTPUT ${docs_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${docs_cpp} "-DINPUTS=${shipped_docs}" -P ${PROJECT_SOURCE_DIR}/cmake/EmbedDocs.cmake
  DEPENDS ${shipped_docs} ${PROJECT_SOURCE_DIR}/cmake/EmbedDocs.cmake
  COMMENT "Embedding the docs the report ships" VERBATIM)

add_library(softvk_conformance
  ${docs_cpp}
  src/compare.cpp
  src/lavapipe.cpp
  src/reference.cpp
  src/oracle.cpp
  src/report.cpp
  ${spirv_cpp})
add_library(softvk::conformance ALIAS softvk_conformance)
target_include_directories(softvk_conformance PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(nlohmann_json REQUIRED)
target_link_libraries(softvk_conformance PUBLIC softvk_scene PRIVATE Vulkan::Vulkan nlohmann_json::nlohmann_json)
softvk_configure_target(softvk_conformance)
