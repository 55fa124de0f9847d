# Install rules and the CMake package: find_package(softvk) gives
# softvk::softvk (the driver), softvk::pipeline, softvk::shaders and softvk::scene.
include(CMakePackageConfigHelpers)

install(TARGETS softvk_pipeline softvk_icd softvk_shaders softvk_scene
  EXPORT softvkTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(dir pipeline icd shaders scene)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(EXPORT softvkTargets NAMESPACE softvk:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/softvk)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/softvkConfig.cmake.in
  ${PROJECT_BINARY_DIR}/softvkConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/softvk)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/softvkConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/softvkConfig.cmake ${PROJECT_BINARY_DIR}/softvkConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/softvk)
