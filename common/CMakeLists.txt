# gmp_common: what the builder, the runtime and the reference solver must agree on.
# No MPI, no PETSc: Eigen and toml11 (header-only) only; hdf5_handle.hpp is header-only and
# compiles against whichever HDF5 its user links. The objects also go into the runtime's libraries,
# so that an installed runtime needs no gmp_common and no Eigen.
add_library(gmp_common_objects OBJECT beam_model.cpp input.cpp output_file.cpp toml_reader.cpp)
target_include_directories(gmp_common_objects PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(gmp_common_objects PUBLIC Eigen3::Eigen PRIVATE toml11::toml11)
# The model layer (model.hpp, mechanism/) is for the full-order solver, the builder and the tests;
# the runtime does not need it.
add_library(gmp_common STATIC $<TARGET_OBJECTS:gmp_common_objects> model.cpp kinematics.cpp null_space.cpp
            mechanism/ancf_beam.cpp mechanism/mechanism.cpp mechanism/mechanism_input.cpp
            mechanism/paraview_series.cpp)
target_include_directories(gmp_common PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(gmp_common PUBLIC Eigen3::Eigen PRIVATE toml11::toml11)
