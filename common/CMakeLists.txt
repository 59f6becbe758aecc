# gmp_common: what the builder, the runtime and the reference solver must agree on.
# No MPI, no PETSc: Eigen and toml11 (header-only) only.
add_library(gmp_common STATIC beam_model.cpp input.cpp output_file.cpp)
target_include_directories(gmp_common PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(gmp_common PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:toml11::toml11>)
