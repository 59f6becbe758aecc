# The test suite (GoogleTest, run by ctest). Folders mirror the layers they test.
find_package(GTest REQUIRED)
include(GoogleTest)

# gmp_add_test(NAME SOURCES... LIBS ...): one GoogleTest binary, its tests registered with ctest.
function(gmp_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    GMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GMP_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

gmp_add_test(test_common
  SOURCES common/test_beam_model.cpp common/test_input.cpp
  LIBS gmp_common)
gmp_add_test(test_reference
  SOURCES reference/test_generalized_alpha.cpp reference/test_fom.cpp
  LIBS gmp_reference)
add_dependencies(test_reference gmp-fom)
