# softvk_icd: the driver objects (device, resources, command buffers, queue).
# Exported as softvk::softvk, the library applications link.
add_library(softvk_icd
  src/command_buffer.cpp
  src/descriptors.cpp
  src/device.cpp
  src/execute.cpp
  src/names.cpp
  src/pipeline.cpp
  src/queue.cpp
  src/readback.cpp
  src/resources.cpp)
add_library(softvk::softvk ALIAS softvk_icd)
# softvk/version.hpp: the project's version, generated.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/softvk/version.hpp @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/softvk/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/softvk)
target_include_directories(softvk_icd PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(softvk_icd PUBLIC softvk_pipeline)
set_target_properties(softvk_icd PROPERTIES OUTPUT_NAME softvk EXPORT_NAME softvk)
softvk_configure_target(softvk_icd)
softvk_optimize_hot(softvk_icd)
