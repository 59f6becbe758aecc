# gmp's FMI 3.0 co-simulation FMU: its binary gmp_fmu.so (a loadable module on the static runtime:
# it needs serial HDF5 and the C/C++ runtime libraries only, and exports the fmi3* functions only)
# and the packager gmp-fmu (libzip), which puts the binary, modelDescription.xml and a database
# into NAME.fmu.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GMP_LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(HDF5_SERIAL REQUIRED IMPORTED_TARGET ${GMP_HDF5_SERIAL_PC})

add_library(gmp_fmu MODULE gmp_fmu_binary.cpp fmu_layout.cpp)
set_target_properties(gmp_fmu PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(gmp_fmu PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gmp_fmu PRIVATE gmp_runtime_static)
target_link_options(gmp_fmu PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined
                    -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/fmi3_exports.map)
set_target_properties(gmp_fmu PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fmi3_exports.map)

add_executable(gmp-fmu gmp_fmu.cpp fmu_layout.cpp)
target_include_directories(gmp-fmu PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gmp-fmu PRIVATE gmp_runtime CLI11::CLI11 PkgConfig::HDF5_SERIAL PkgConfig::GMP_LIBZIP)
add_dependencies(gmp-fmu gmp_fmu)
install(TARGETS gmp-fmu RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS gmp_fmu LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
