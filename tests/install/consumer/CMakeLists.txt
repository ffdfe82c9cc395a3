# A project outside the tree that uses an installed dynchan as the README's "Library" section says.
cmake_minimum_required(VERSION 3.25)
project(dynchan_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(dynchan 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE dynchan::core dynchan::io dynchan::planners)
