# The test suite (GoogleTest, run by ctest). Folders mirror the layers they test.
find_package(GTest REQUIRED)
include(GoogleTest)

# Labels: "unit" needs no MPI and no database (ctest -L unit runs in seconds); "mpi" runs
# gmp-build under mpiexec or reads the databases that the MPI fixture builds.

# gmp_add_test(NAME SOURCES... LIBS ...): one GoogleTest binary of unit tests, registered with ctest.
function(gmp_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    GMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GMP_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS unit)
endfunction()

gmp_add_test(test_common
  SOURCES common/test_beam_model.cpp common/test_input.cpp common/test_interpolation.cpp common/test_tensor_grid.cpp
          common/test_mechanism.cpp common/test_kinematics.cpp common/test_scenario.cpp
  LIBS gmp_common)
gmp_add_test(test_reference
  SOURCES reference/test_generalized_alpha.cpp reference/test_fom.cpp reference/test_mechanisms.cpp
  LIBS gmp_reference)
add_dependencies(test_reference gmp-fom)

find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5_SERIAL REQUIRED IMPORTED_TARGET ${GMP_HDF5_SERIAL_PC})

# The runtime and gmp-sim depend on Eigen and serial HDF5 only.
add_test(NAME runtime_links_no_mpi
         COMMAND sh -c "! ldd $<TARGET_FILE:gmp_runtime> $<TARGET_FILE:gmp-sim> | grep -E 'libmpi|petsc|slepc'")
set_tests_properties(runtime_links_no_mpi PROPERTIES LABELS unit)

if(NOT GMP_BUILD_BUILDER)
  return()  # everything below reads databases that gmp-build makes
endif()

# The builder's tests read databases that a ctest fixture builds once with mpiexec. The launcher
# comes from FindMPI; Open MPI also needs --oversubscribe to run 3 ranks on 2 cores.
find_package(MPI REQUIRED COMPONENTS C)
set(gmp_oversubscribe "")
execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE gmp_mpiexec_version ERROR_QUIET)
if(gmp_mpiexec_version MATCHES "Open MPI|OpenRTE")
  set(gmp_oversubscribe "--oversubscribe --bind-to none")
endif()
set(GMP_MPIEXEC_EXTRA_FLAGS "${gmp_oversubscribe}" CACHE STRING "the tests' mpiexec flags after MPIEXEC_PREFLAGS")
list(JOIN MPIEXEC_PREFLAGS " " GMP_MPIEXEC_PREFLAGS_TEXT)
set(GMP_MPIEXEC_COMMAND "${MPIEXEC_EXECUTABLE} ${GMP_MPIEXEC_PREFLAGS_TEXT} ${GMP_MPIEXEC_EXTRA_FLAGS} ${MPIEXEC_NUMPROC_FLAG}")
message(STATUS "gmp tests launch MPI jobs with: ${GMP_MPIEXEC_COMMAND} N ...")
set(GMP_DB_DIR ${CMAKE_BINARY_DIR}/tests/db)
set(GMP_MPI_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;GMP_MPIEXEC=${GMP_MPIEXEC_COMMAND}")
add_test(NAME builder_databases
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/builder/make_databases.sh ${GMP_DB_DIR}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(builder_databases PROPERTIES FIXTURES_SETUP builder_dbs
                     ENVIRONMENT "${GMP_MPI_ENV}" TIMEOUT 900 RUN_SERIAL TRUE LABELS mpi)
gmp_add_test(test_builder_units SOURCES builder/test_mechanism_point.cpp builder/test_several_coordinates.cpp
             LIBS gmp_builder)
add_executable(test_builder builder/test_builder.cpp)
target_link_libraries(test_builder PRIVATE gmp_common PkgConfig::HDF5_SERIAL GTest::gtest_main)
set_target_properties(test_builder PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_compile_definitions(test_builder PRIVATE GMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           GMP_BIN_DIR="${CMAKE_BINARY_DIR}/bin" GMP_DB_DIR="${GMP_DB_DIR}"
                           GMP_MPIEXEC="${GMP_MPIEXEC_COMMAND}")
add_dependencies(test_builder gmp-build)
gtest_discover_tests(test_builder DISCOVERY_TIMEOUT 60
                     PROPERTIES FIXTURES_REQUIRED builder_dbs ENVIRONMENT "${GMP_MPI_ENV}" TIMEOUT 600 LABELS mpi)

# The runtime: against the full model, independent computations and damaged databases.
add_executable(test_runtime runtime/test_runtime.cpp)
target_link_libraries(test_runtime PRIVATE gmp_runtime gmp_reference PkgConfig::HDF5_SERIAL GTest::gtest_main)
target_include_directories(test_runtime PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(test_runtime PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_compile_definitions(test_runtime PRIVATE GMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           GMP_BIN_DIR="${CMAKE_BINARY_DIR}/bin" GMP_DB_DIR="${GMP_DB_DIR}")
add_dependencies(test_runtime gmp-sim)
gtest_discover_tests(test_runtime DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED builder_dbs TIMEOUT 600 LABELS mpi)

# The database format's versions: a file of each supported minor version (runtime linked
# statically, for its loader's version).
add_executable(test_database_versions runtime/test_database_versions.cpp)
target_link_libraries(test_database_versions PRIVATE gmp_runtime_checked PkgConfig::HDF5_SERIAL
                      GTest::gtest_main)
set_target_properties(test_database_versions PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_compile_definitions(test_database_versions PRIVATE GMP_DB_DIR="${GMP_DB_DIR}")
gtest_discover_tests(test_database_versions DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED builder_dbs LABELS mpi)

add_executable(test_scenario runtime/test_scenario.cpp)
target_link_libraries(test_scenario PRIVATE gmp_runtime gmp_common PkgConfig::HDF5_SERIAL GTest::gtest_main)
target_include_directories(test_scenario PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(test_scenario PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_compile_definitions(test_scenario PRIVATE GMP_DB_DIR="${GMP_DB_DIR}" GMP_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(test_scenario gmp-sim)
gtest_discover_tests(test_scenario DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED builder_dbs LABELS mpi)

# The real-time contract: no allocation in the step (runtime linked statically, malloc wrapped).
add_executable(test_one_core runtime/test_one_core.cpp)
target_link_libraries(test_one_core PRIVATE gmp_runtime_checked gmp_reference gmp_common GTest::gtest_main)
target_include_directories(test_one_core PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(test_one_core PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_compile_definitions(test_one_core PRIVATE GMP_DB_DIR="${GMP_DB_DIR}")
gtest_discover_tests(test_one_core DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED builder_dbs LABELS mpi)
add_executable(test_no_alloc runtime/test_no_alloc.cpp)
target_link_libraries(test_no_alloc PRIVATE gmp_runtime_checked GTest::gtest_main
                      -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
set_target_properties(test_no_alloc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_compile_definitions(test_no_alloc PRIVATE GMP_DB_DIR="${GMP_DB_DIR}")
gtest_discover_tests(test_no_alloc DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED builder_dbs LABELS mpi)

# The header compiles as C, and a C program links the shared library.
add_executable(c_api_test runtime/c_api_test.c)
set_target_properties(c_api_test PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(c_api_test PRIVATE gmp_runtime m)
add_test(NAME runtime_c_api COMMAND c_api_test ${GMP_DB_DIR}/1eig_1static.h5)
set_tests_properties(runtime_c_api PROPERTIES FIXTURES_REQUIRED builder_dbs LABELS mpi)
# The README's first run from C (examples/first_run.c) against gmp-sim.
add_executable(example_first_run ${PROJECT_SOURCE_DIR}/examples/first_run.c)
set_target_properties(example_first_run PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(example_first_run PRIVATE gmp_runtime m)
add_test(NAME readme_first_run
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/runtime/first_run.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:example_first_run> $<TARGET_FILE:gmp-sim> ${GMP_DB_DIR}/crank_motor.h5)
set_tests_properties(readme_first_run PROPERTIES FIXTURES_REQUIRED builder_dbs LABELS mpi)
# The FMU through a small importer (dlopen, libzip, libxml2), against the C API.
if(GMP_BUILD_FMU)
  pkg_check_modules(GMP_LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
  pkg_check_modules(GMP_LIBZIP_TEST REQUIRED IMPORTED_TARGET libzip)
  add_executable(test_fmu fmu/test_fmu.cpp)
  target_link_libraries(test_fmu PRIVATE gmp_runtime PkgConfig::GMP_LIBZIP_TEST PkgConfig::GMP_LIBXML2 GTest::gtest_main
                        ${CMAKE_DL_LIBS})
  target_include_directories(test_fmu PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(test_fmu PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_compile_definitions(test_fmu PRIVATE GMP_BIN_DIR="${CMAKE_BINARY_DIR}/bin" GMP_DB_DIR="${GMP_DB_DIR}")
  add_dependencies(test_fmu gmp-fmu gmp_fmu)
  gtest_discover_tests(test_fmu DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED builder_dbs TIMEOUT 600 LABELS mpi)
endif()
# The Python module, against gmp-sim and closed forms (Debian's python3, which has numpy).
if(GMP_BUILD_PYTHON)
  add_test(NAME python_module COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_gmp.py -v)
  set_tests_properties(python_module PROPERTIES FIXTURES_REQUIRED builder_dbs LABELS mpi
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GMP_DB_DIR=${GMP_DB_DIR};GMP_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
  # examples/crank_motor.py against gmp-sim.
  add_test(NAME example_python COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/runtime/example_python.sh
           ${PROJECT_SOURCE_DIR} $<TARGET_FILE:gmp-sim> ${GMP_DB_DIR}/crank_motor.h5)
  set_tests_properties(example_python PROPERTIES FIXTURES_REQUIRED builder_dbs LABELS mpi
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
  # gmp-fom's and gmp-sim's ParaView series, read back with VTK (Debian's python3-vtk9).
  add_test(NAME paraview_output COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_paraview.py -v)
  set_tests_properties(paraview_output PROPERTIES FIXTURES_REQUIRED builder_dbs LABELS mpi
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GMP_DB_DIR=${GMP_DB_DIR};GMP_BIN_DIR=${CMAKE_BINARY_DIR}/bin;GMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# gmp-fom's slider-crank rod under rotation against an independent chain of point masses
# (jobs/chain_model.py; Debian's python3 with numpy, about 20 s).
add_test(NAME fom_against_chain_model COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_crank_frequency.py -v)
set_tests_properties(fom_against_chain_model PROPERTIES TIMEOUT 600
  ENVIRONMENT "GMP_BIN_DIR=${CMAKE_BINARY_DIR}/bin;GMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# Installing and embedding the runtime (CMake and pkg-config, shared and static, C and C++) is
# checked by jobs/test_embedding.sh, which jobs/test.sh runs after ctest.
