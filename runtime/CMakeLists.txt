# libgmp_runtime: the reduced simulator that simulators link. Eigen and serial HDF5 only
# (pkg-config hdf5-serial); toml11 is header-only and reaches it through gmp_common.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5_SERIAL REQUIRED IMPORTED_TARGET hdf5-serial)

set(GMP_RUNTIME_SOURCES database.cpp simulator.cpp gmp_runtime.cpp)

# Shared and static libraries from the same objects.
add_library(gmp_runtime_objects OBJECT ${GMP_RUNTIME_SOURCES})
target_include_directories(gmp_runtime_objects PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(gmp_runtime_objects PUBLIC gmp_common PkgConfig::HDF5_SERIAL Eigen3::Eigen)
set_target_properties(gmp_runtime_objects PROPERTIES C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden)

add_library(gmp_runtime SHARED $<TARGET_OBJECTS:gmp_runtime_objects>)
add_library(gmp_runtime_static STATIC $<TARGET_OBJECTS:gmp_runtime_objects>)
foreach(t gmp_runtime gmp_runtime_static)
  target_include_directories(${t} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:include>)
endforeach()
target_link_libraries(gmp_runtime PRIVATE gmp_common PkgConfig::HDF5_SERIAL)
target_link_libraries(gmp_runtime_static PUBLIC gmp_common $<BUILD_INTERFACE:PkgConfig::HDF5_SERIAL>
                                                $<INSTALL_INTERFACE:hdf5_serial>)
target_link_options(gmp_runtime PRIVATE -Wl,--exclude-libs,ALL)  # export the C API only
set_target_properties(gmp_runtime PROPERTIES OUTPUT_NAME gmp_runtime VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME runtime)
set_target_properties(gmp_runtime_static PROPERTIES OUTPUT_NAME gmp_runtime EXPORT_NAME runtime_static)
# The C interface is what the shared library exports.
target_compile_definitions(gmp_runtime_objects PRIVATE GMP_RUNTIME_BUILD)

# A copy compiled with Eigen's allocation guard and assertions on, for the no-allocation test.
add_library(gmp_runtime_checked STATIC ${GMP_RUNTIME_SOURCES})
target_include_directories(gmp_runtime_checked PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR})
target_link_libraries(gmp_runtime_checked PUBLIC gmp_common PkgConfig::HDF5_SERIAL Eigen3::Eigen)
target_compile_definitions(gmp_runtime_checked PUBLIC EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(gmp_runtime_checked PUBLIC -UNDEBUG)

add_executable(gmp-sim gmp_sim.cpp)
target_link_libraries(gmp-sim PRIVATE gmp_runtime gmp_common CLI11::CLI11 PkgConfig::HDF5_SERIAL)
target_include_directories(gmp-sim PRIVATE ${PROJECT_SOURCE_DIR})

# Installation: headers, libraries, a CMake package (find_package(gmp_runtime) -> gmp::runtime)
# and a pkg-config file.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(FILES include/gmp_runtime.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS gmp_runtime gmp_runtime_static EXPORT gmp_runtimeTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS gmp_common EXPORT gmp_runtimeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS gmp-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT gmp_runtimeTargets NAMESPACE gmp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gmp_runtime)
configure_package_config_file(gmp_runtimeConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/gmp_runtimeConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gmp_runtime)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gmp_runtimeConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gmp_runtimeConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/gmp_runtimeConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gmp_runtime)
configure_file(gmp_runtime.pc.in ${CMAKE_CURRENT_BINARY_DIR}/gmp_runtime.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gmp_runtime.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
