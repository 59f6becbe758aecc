# gmp: Global Modal Parametrization for real-time flexible multibody simulation.
#
# The folders are the layers of the pipeline; a lower layer never includes an upper one:
#   common/     the FE model, the input schema and parser, the integrator coefficients (no MPI)
#   reference/  gmp-fom, the full-order DAE reference solver (common + Eigen)
#   builder/    gmp-build, the MPI/PETSc/SLEPc database builder (GMP_BUILD_BUILDER)
#   runtime/    libgmp_runtime and gmp-sim, Eigen and serial HDF5 only
#   fmu/        gmp-fmu and the FMI 3.0 co-simulation FMU's binary on the runtime, libzip (GMP_BUILD_FMU)
#   python/     the Python module gmp on the runtime, pybind11 (GMP_BUILD_PYTHON)
#   bench/      gmp-bench, Google Benchmark (GMP_BUILD_BENCH)
# A simulator vendor builds the runtime alone, without MPI, PETSc, pybind11 or Google Benchmark:
#   cmake -S . -B build -DGMP_BUILD_BUILDER=OFF -DGMP_BUILD_BENCH=OFF -DGMP_BUILD_PYTHON=OFF -DGMP_BUILD_FMU=OFF -DGMP_BUILD_TESTS=OFF
cmake_minimum_required(VERSION 3.25)
project(gmp VERSION 0.7.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Installed executables find the installed libraries next to them (no LD_LIBRARY_PATH).
include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

option(GMP_BUILD_TESTS "Build the test suite (the tests that need databases need the builder)" ON)
option(GMP_BUILD_BUILDER "Build gmp-build (needs MPI, PETSc, SLEPc and parallel HDF5)" ON)
option(GMP_BUILD_BENCH "Build gmp-bench (needs Google Benchmark)" ON)
option(GMP_BUILD_FMU "Build gmp-fmu and the FMU binary (needs libzip)" ON)
option(GMP_BUILD_PYTHON "Build the Python module gmp (needs pybind11 and Debian's python3-dev)" ON)
# Debian's interpreter, which has numpy (another python3 may come first on PATH).
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the module is built for")
# pkg-config names of the two HDF5 flavours: Debian's by default; Spack and conda ship hdf5.pc.
set(GMP_HDF5_SERIAL_PC "hdf5-serial" CACHE STRING "pkg-config module of the serial HDF5 (runtime)")
set(GMP_HDF5_PARALLEL_PC "hdf5-openmpi" CACHE STRING "pkg-config module of the parallel HDF5 (builder)")
option(GMP_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GMP_FUZZ "Build only the libFuzzer targets (needs clang)" OFF)
if(GMP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# The largest mode count with fixed-size step kernels (runtime/kernels/reduced_equations.hpp):
# each size is one more instantiation of the same templates, minutes of compile time under the
# sanitizers, so their build and the fuzzers' compile the sizes 1 and 2 only.
if(GMP_SANITIZE OR GMP_FUZZ)
  set(GMP_FIXED_KERNEL_MAX_DEFAULT 2)
else()
  set(GMP_FIXED_KERNEL_MAX_DEFAULT 8)
endif()
set(GMP_FIXED_KERNEL_MAX ${GMP_FIXED_KERNEL_MAX_DEFAULT} CACHE STRING "The largest mode count with fixed-size step kernels")
add_compile_definitions(GMP_FIXED_KERNEL_MAX=${GMP_FIXED_KERNEL_MAX})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(toml11 3.7 REQUIRED)
find_package(CLI11 2.1 REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)

# The runtime's sources (runtime/), listed once for its libraries and for the database fuzzer.
set(GMP_RUNTIME_FILES database.cpp kernels/imposed_kernel.cpp kernels/free_kernel.cpp simulator.cpp simulator_free.cpp simulator_fixed.cpp tensor_simulator.cpp tensor_simulator_free.cpp gmp_runtime.cpp)

if(GMP_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(common)
add_subdirectory(reference)
if(GMP_BUILD_BUILDER)
  add_subdirectory(builder)
endif()
add_subdirectory(runtime)
if(GMP_BUILD_FMU)
  add_subdirectory(fmu)
endif()
if(GMP_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(GMP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(GMP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
