# The full-order reference: a model's index-3 DAE solved with generalized-α, and its statics.
add_library(gmp_reference STATIC dae_solver.cpp fom.cpp static_solver.cpp)
target_link_libraries(gmp_reference PUBLIC gmp_common)

add_executable(gmp-fom gmp_fom.cpp)
target_link_libraries(gmp-fom PRIVATE gmp_reference CLI11::CLI11)
install(TARGETS gmp-fom RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
