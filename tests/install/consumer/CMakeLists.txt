# A project outside the softvk tree that uses the installed package: every
# exported target, built with warnings as errors (the package's interface
# brings the compile options its headers need).
cmake_minimum_required(VERSION 3.25)
project(softvk_consumer LANGUAGES CXX)
find_package(softvk 0.1 REQUIRED)
add_executable(consumer main.cpp scene_render.cpp)
target_compile_options(consumer PRIVATE -Wall -Wextra -Werror)
target_link_libraries(consumer PRIVATE softvk::softvk softvk::shaders softvk::pipeline softvk::scene)
