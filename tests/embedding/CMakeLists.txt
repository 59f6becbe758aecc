# Projects outside gmp that use an installed runtime the CMake way (jobs/test_embedding.sh):
# a C program and a C++ program, each against the shared and the static library.
#   cmake -S tests/embedding -B B -DCMAKE_PREFIX_PATH=PREFIX -DGMP_LANGUAGE=C|CXX
cmake_minimum_required(VERSION 3.25)
set(GMP_LANGUAGE C CACHE STRING "C or CXX: the consumer's only language")
project(gmp_consumer LANGUAGES ${GMP_LANGUAGE})
find_package(gmp_runtime REQUIRED COMPONENTS static)
if(GMP_LANGUAGE STREQUAL "C")
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/../runtime/c_api_test.c)
else()
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/consumer.cpp)
endif()
add_executable(consumer_shared ${source})
target_link_libraries(consumer_shared PRIVATE gmp::runtime)
add_executable(consumer_static ${source})
target_link_libraries(consumer_static PRIVATE gmp::runtime_static)
