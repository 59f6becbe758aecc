# The Python module `gmp` (pybind11 from Debian), on the static runtime (its objects are
# position-independent). Built for Debian's /usr/bin/python3, which has numpy; the module goes to
# build/python/gmp*.so (PYTHONPATH=build/python).
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)
pybind11_add_module(gmp_python NO_EXTRAS gmp_python.cpp)  # no LTO (its wrapper warns), no strip
set_target_properties(gmp_python PROPERTIES OUTPUT_NAME gmp LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(gmp_python PRIVATE gmp_runtime_static)
target_include_directories(gmp_python PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/runtime/include)
