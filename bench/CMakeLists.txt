# gmp-bench: ns per step of the reduced model (each mode set, linear and cubic) and of the full one.
find_package(benchmark REQUIRED)
add_executable(gmp-bench gmp_bench.cpp)
target_link_libraries(gmp-bench PRIVATE gmp_runtime_static gmp_reference benchmark::benchmark)
target_include_directories(gmp-bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(gmp-bench PRIVATE GMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
