# Small programs that record command buffers from C++. Each writes a PNG;
# the tests run them (see tests/CMakeLists.txt).
foreach(example triangle render_to_texture)
  add_executable(example_${example} ${example}.cpp)
  target_link_libraries(example_${example} PRIVATE softvk_icd softvk_shaders softvk_scene)
  softvk_configure_target(example_${example})
endforeach()
