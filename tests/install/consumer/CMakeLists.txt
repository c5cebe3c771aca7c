# A project outside focustool's tree that uses an installed focus package.
cmake_minimum_required(VERSION 3.20)
project(focus_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(focus 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE focus::focus focus::cli)
