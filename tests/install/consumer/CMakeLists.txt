# A project outside the softvk tree that uses the installed package.
cmake_minimum_required(VERSION 3.25)
project(softvk_consumer LANGUAGES CXX)
find_package(softvk 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE softvk::softvk softvk::shaders)
