# A project outside gmp that uses the installed runtime the CMake way (tests/runtime/install_test.sh).
cmake_minimum_required(VERSION 3.25)
project(gmp_consumer LANGUAGES C CXX)
find_package(gmp_runtime REQUIRED)
add_executable(consumer ../c_api_test.c)
target_link_libraries(consumer PRIVATE gmp::runtime m)
