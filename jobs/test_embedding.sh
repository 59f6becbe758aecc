#!/usr/bin/env bash
# Embedding the runtime, as a simulator vendor does it (jobs/test.sh runs this after ctest):
#   1. configure and build the runtime alone (no MPI, PETSc, SLEPc or Google Benchmark), install
#      it into a scratch prefix, and check that the installed gmp-sim starts without
#      LD_LIBRARY_PATH (relative RPATH);
#   2. build a C and a C++ program against the installed library with CMake (find_package) and
#      with pkg-config, each linked to the shared and to the static library, and run them on a
#      database of the test fixture.
#   bash jobs/test_embedding.sh [DB.h5]   (default: build/tests/db/1eig_1static.h5)
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_install_packages
db=${1:-$GMP_BUILD/tests/db/1eig_1static.h5}
[[ -f $db ]] || { echo "test_embedding: no database $db (run jobs/test.sh first)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
step() { echo "test_embedding: $*"; }

# 1. The runtime alone. MPI is hidden from CMake, so a dependency on it would fail the configure.
step "runtime-only build (GMP_BUILD_BUILDER=OFF GMP_BUILD_BENCH=OFF GMP_BUILD_PYTHON=OFF GMP_BUILD_FMU=OFF GMP_BUILD_TESTS=OFF)"
cmake -S "$GMP_ROOT" -B "$work/runtime" -DCMAKE_BUILD_TYPE=Release -DGMP_BUILD_BUILDER=OFF -DGMP_BUILD_BENCH=OFF \
  -DGMP_BUILD_PYTHON=OFF -DGMP_BUILD_FMU=OFF -DGMP_BUILD_TESTS=OFF -DCMAKE_DISABLE_FIND_PACKAGE_MPI=ON -DCMAKE_DISABLE_FIND_PACKAGE_benchmark=ON > "$work/configure.log"
if grep -qiE '^(PETSC|SLEPC|MPI)_' "$work/runtime/CMakeCache.txt"; then
  echo "test_embedding: the runtime-only configure looked for PETSc, SLEPc or MPI"; exit 1
fi
cmake --build "$work/runtime" -j"$GMP_CORES" > "$work/build.log"
cmake --install "$work/runtime" --prefix "$prefix" > /dev/null
for f in include/gmp_runtime.h include/gmp_status.h lib/libgmp_runtime.so lib/libgmp_runtime.a bin/gmp-sim bin/gmp-fom \
         lib/cmake/gmp_runtime/gmp_runtimeConfig.cmake lib/pkgconfig/gmp_runtime.pc; do
  [[ -e $prefix/$f ]] || { echo "test_embedding: $f was not installed"; exit 1; }
done
if ldd "$prefix/lib/libgmp_runtime.so" | grep -E 'libmpi|petsc|slepc|libstdc\+\+.*not found'; then exit 1; fi
step "installed gmp-sim, no LD_LIBRARY_PATH"
env -u LD_LIBRARY_PATH "$prefix/bin/gmp-sim" "$db" -o "$work/sim.csv" --t-end 0.001 2> "$work/sim.log" \
  || { cat "$work/sim.log"; exit 1; }

# 2. Consumers. Each prints its tip displacement and checks its statuses.
run() { step "$1"; shift; env -u LD_LIBRARY_PATH "$@" "$db"; }
for lang in C CXX; do
  cmake -S "$GMP_ROOT/tests/embedding" -B "$work/cmake_$lang" -DGMP_LANGUAGE=$lang -DCMAKE_PREFIX_PATH="$prefix" \
    > /dev/null
  cmake --build "$work/cmake_$lang" > /dev/null
  run "CMake, $lang, shared" "$work/cmake_$lang/consumer_shared"
  run "CMake, $lang, static" "$work/cmake_$lang/consumer_static"
  ! ldd "$work/cmake_$lang/consumer_static" | grep -q libgmp_runtime || { echo "static consumer needs the .so"; exit 1; }
done
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
rpath="-Wl,-rpath,$prefix/lib"
cc -std=c99 "$GMP_ROOT/tests/runtime/c_api_test.c" -o "$work/pc_c_shared" $(pkg-config --cflags --libs gmp_runtime) $rpath -lm
run "pkg-config, C, shared" "$work/pc_c_shared"
# Static: the archive by name (-l:libgmp_runtime.a), the rest from Libs.private and Requires.private.
static_libs=$(pkg-config --static --libs gmp_runtime | sed 's/-lgmp_runtime/-l:libgmp_runtime.a/')
cc -std=c99 "$GMP_ROOT/tests/runtime/c_api_test.c" -o "$work/pc_c_static" $(pkg-config --cflags gmp_runtime) $static_libs
run "pkg-config, C, static" "$work/pc_c_static"
c++ -std=c++17 "$GMP_ROOT/tests/embedding/consumer.cpp" -o "$work/pc_cxx_shared" $(pkg-config --cflags --libs gmp_runtime) $rpath
run "pkg-config, C++, shared" "$work/pc_cxx_shared"
c++ -std=c++17 "$GMP_ROOT/tests/embedding/consumer.cpp" -o "$work/pc_cxx_static" $(pkg-config --cflags gmp_runtime) $static_libs
run "pkg-config, C++, static" "$work/pc_cxx_static"
! ldd "$work/pc_c_static" | grep -q libgmp_runtime || { echo "static consumer needs the .so"; exit 1; }
step "all embeddings work"
