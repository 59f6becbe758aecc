# The database builder: MPI, PETSc, SLEPc and parallel HDF5 (pkg-config ${GMP_HDF5_PARALLEL_PC}).
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc>=3.18)
pkg_check_modules(SLEPC REQUIRED IMPORTED_TARGET SLEPc>=3.18)
pkg_check_modules(HDF5_MPI REQUIRED IMPORTED_TARGET ${GMP_HDF5_PARALLEL_PC})

add_library(gmp_builder STATIC saddle.cpp veering.cpp mechanism_point.cpp point_solver.cpp database_writer.cpp
            checkpoint.cpp build_mechanism.cpp build_tables.cpp build_grid.cpp build_modes.cpp
            build_points.cpp build_refine.cpp build_tracking.cpp build_write.cpp)
target_link_libraries(gmp_builder PUBLIC gmp_common PkgConfig::SLEPC PkgConfig::PETSC
                                         PkgConfig::HDF5_MPI MPI::MPI_CXX MPI::MPI_C)

add_executable(gmp-build gmp_build.cpp)
target_link_libraries(gmp-build PRIVATE gmp_builder CLI11::CLI11)
install(TARGETS gmp-build RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
