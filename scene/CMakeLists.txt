# softvk_scene: image files (and, with the renderer, meshes and scene files).
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(nlohmann_json REQUIRED)
find_package(JPEG REQUIRED)

add_library(softvk_scene
  src/files.cpp
  src/image_checks.cpp
  src/image_file.cpp
  src/jpeg.cpp
  src/mesh.cpp
  src/plan.cpp
  src/ply.cpp
  src/renderer.cpp
  src/scene.cpp
  src/scene_file.cpp
  src/texture.cpp)
add_library(softvk::scene ALIAS softvk_scene)
target_include_directories(softvk_scene PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(softvk_scene PUBLIC softvk_icd softvk_shaders PRIVATE PkgConfig::STB JPEG::JPEG nlohmann_json::nlohmann_json)
set_target_properties(softvk_scene PROPERTIES EXPORT_NAME scene)
softvk_configure_target(softvk_scene)
softvk_optimize_hot(softvk_scene)
