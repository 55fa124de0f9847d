# softvk_shaders: the C++ functor shaders (header-only: they are templates
# instantiated by the pipelines that use them).
add_library(softvk_shaders INTERFACE)
add_library(softvk::shaders ALIAS softvk_shaders)
target_include_directories(softvk_shaders INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(softvk_shaders INTERFACE softvk_icd)
set_target_properties(softvk_shaders PROPERTIES EXPORT_NAME shaders)
