# gmp_common: the input files (toml_reader, mechanism/mechanism_input), the model layer
# (model.hpp, mechanism/) and what the executables share, for the full-order solver, the builder,
# gmp-sim and the tests. No MPI, no PETSc: Eigen and toml11 (header-only) only. The runtime library
# compiles none of it: it needs the header-only parts of common/ (the database schema,
# hdf5_handle.hpp, interpolation.hpp, generalized_alpha.hpp) alone.
add_library(gmp_common STATIC beam_model.cpp output_file.cpp toml_reader.cpp model.cpp kinematics.cpp null_space.cpp
            mechanism/ancf_beam.cpp mechanism/mechanism.cpp mechanism/mechanism_input.cpp
            mechanism/paraview_series.cpp)
target_include_directories(gmp_common PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(gmp_common PUBLIC Eigen3::Eigen PRIVATE toml11::toml11)
