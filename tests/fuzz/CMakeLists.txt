# libFuzzer targets (clang only): configure a separate build with
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DGMP_FUZZ=ON   (jobs/fuzz.sh does it)
set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5_SERIAL_FUZZ REQUIRED IMPORTED_TARGET ${GMP_HDF5_SERIAL_PC})
set(gmp_fuzz_model_sources ${PROJECT_SOURCE_DIR}/common/model.cpp ${PROJECT_SOURCE_DIR}/common/mechanism/ancf_beam.cpp
    ${PROJECT_SOURCE_DIR}/common/mechanism/mechanism.cpp ${PROJECT_SOURCE_DIR}/common/mechanism/mechanism_input.cpp)
add_executable(fuzz_input fuzz_input.cpp ${PROJECT_SOURCE_DIR}/common/toml_reader.cpp
               ${PROJECT_SOURCE_DIR}/common/beam_model.cpp ${gmp_fuzz_model_sources})
list(TRANSFORM GMP_RUNTIME_FILES PREPEND ${PROJECT_SOURCE_DIR}/runtime/ OUTPUT_VARIABLE gmp_fuzz_runtime_sources)
add_executable(fuzz_database fuzz_database.cpp ${gmp_fuzz_runtime_sources})
# The step kernels' templates without debug information (the loader is what is fuzzed).
set_source_files_properties(${PROJECT_SOURCE_DIR}/runtime/kernels/imposed_kernel.cpp
                            ${PROJECT_SOURCE_DIR}/runtime/kernels/free_kernel.cpp PROPERTIES COMPILE_OPTIONS -g0)
foreach(t fuzz_input fuzz_database)
  target_compile_options(${t} PRIVATE ${fuzz_flags})
  target_link_options(${t} PRIVATE ${fuzz_flags})
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/runtime/include)
  target_link_libraries(${t} PRIVATE Eigen3::Eigen toml11::toml11)
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()
target_link_libraries(fuzz_database PRIVATE PkgConfig::HDF5_SERIAL_FUZZ)
