# libgmp_runtime: the reduced simulator that simulators link. Eigen (header-only, private) and
# serial HDF5 (pkg-config ${GMP_HDF5_SERIAL_PC}) only; it parses no input file (the headers of
# common/ it uses, the schema, the interpolation and generalized-α, are header-only).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5_SERIAL REQUIRED IMPORTED_TARGET ${GMP_HDF5_SERIAL_PC})

set(GMP_RUNTIME_SOURCES ${GMP_RUNTIME_FILES})
if(GMP_SANITIZE)
  # The step kernels' templates without debug information: half their compile time under the
  # sanitizers (a report there still names the function).
  set_source_files_properties(kernels/imposed_kernel.cpp kernels/free_kernel.cpp PROPERTIES COMPILE_OPTIONS -g0)
endif()

# Shared and static libraries from the same objects.
add_library(gmp_runtime_objects OBJECT ${GMP_RUNTIME_SOURCES})
target_include_directories(gmp_runtime_objects PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(gmp_runtime_objects PUBLIC PkgConfig::HDF5_SERIAL Eigen3::Eigen)
set_target_properties(gmp_runtime_objects PROPERTIES C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden)
set(GMP_RUNTIME_OBJECTS $<TARGET_OBJECTS:gmp_runtime_objects>)

add_library(gmp_runtime SHARED ${GMP_RUNTIME_OBJECTS})
add_library(gmp_runtime_static STATIC ${GMP_RUNTIME_OBJECTS})
foreach(t gmp_runtime gmp_runtime_static)
  target_include_directories(${t} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
target_link_libraries(gmp_runtime PRIVATE PkgConfig::HDF5_SERIAL)
# A static archive of C++ objects: its users link HDF5, the C++ library and libm, also from C.
target_link_libraries(gmp_runtime_static INTERFACE $<BUILD_INTERFACE:PkgConfig::HDF5_SERIAL>
                      $<INSTALL_INTERFACE:gmp::hdf5_serial> stdc++ m)
target_link_options(gmp_runtime PRIVATE -Wl,--exclude-libs,ALL)  # export the C API only
# Before 1.0 every minor version may change the C API (0.2: gmp_reset and gmp_set_inputs without
# the slider beam's load argument; 0.3: several rigid coordinates, gmp_n_coordinates,
# gmp_reset_inputs, ...; 0.4: free coordinates with several, gmp_reset_coordinates; 0.5: the modes
# read on request, gmp_load_dofs before gmp_get_dofs; 0.6: the one-coordinate calls wrappers over
# the general ones; 0.7: the database's scenario, gmp_scenario_*, and gmp_mode_set), so the soname
# carries major.minor: libgmp_runtime.so.0.7.
set_target_properties(gmp_runtime PROPERTIES OUTPUT_NAME gmp_runtime VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR} EXPORT_NAME runtime)
set_target_properties(gmp_runtime_static PROPERTIES OUTPUT_NAME gmp_runtime EXPORT_NAME runtime_static)
# The C interface is what the shared library exports.
target_compile_definitions(gmp_runtime_objects PRIVATE GMP_RUNTIME_BUILD)

# A copy compiled with Eigen's allocation guard and assertions on, for the no-allocation test.
add_library(gmp_runtime_checked STATIC ${GMP_RUNTIME_SOURCES})
target_include_directories(gmp_runtime_checked PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR})
target_link_libraries(gmp_runtime_checked PUBLIC PkgConfig::HDF5_SERIAL Eigen3::Eigen)
target_compile_definitions(gmp_runtime_checked PUBLIC EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(gmp_runtime_checked PUBLIC -UNDEBUG)

add_executable(gmp-sim gmp_sim.cpp)
target_link_libraries(gmp-sim PRIVATE gmp_runtime gmp_common CLI11::CLI11 PkgConfig::HDF5_SERIAL)
target_include_directories(gmp-sim PRIVATE ${PROJECT_SOURCE_DIR})

# An example host program in plain C: a controller in the host driving the reduced model.
add_executable(gmp-host-servo examples/host_servo.c)
set_target_properties(gmp-host-servo PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
target_link_libraries(gmp-host-servo PRIVATE gmp_runtime m)

# Installation: the header, both libraries, gmp-sim, a CMake package (find_package(gmp_runtime)
# -> gmp::runtime, and gmp::runtime_static where HDF5 is found) and a pkg-config file.
include(CMakePackageConfigHelpers)
set(GMP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/gmp_runtime)
install(FILES include/gmp_runtime.h include/gmp_status.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS gmp_runtime EXPORT gmp_runtimeTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS gmp_runtime_static EXPORT gmp_runtimeStaticTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS gmp-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT gmp_runtimeTargets NAMESPACE gmp:: DESTINATION ${GMP_CMAKE_DIR})
install(EXPORT gmp_runtimeStaticTargets NAMESPACE gmp:: DESTINATION ${GMP_CMAKE_DIR})
configure_package_config_file(gmp_runtimeConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/gmp_runtimeConfig.cmake
                              INSTALL_DESTINATION ${GMP_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gmp_runtimeConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)  # before 1.0 a minor version may break the API
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gmp_runtimeConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/gmp_runtimeConfigVersion.cmake DESTINATION ${GMP_CMAKE_DIR})
configure_file(gmp_runtime.pc.in ${CMAKE_CURRENT_BINARY_DIR}/gmp_runtime.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gmp_runtime.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
