#!/usr/bin/env bash
# Installs the project into a scratch prefix, then builds a consumer with find_package(gmp_runtime)
# and another with pkg-config, and runs both on a database.
#   install_test.sh BUILD_DIR SOURCE_DIR DB.h5
set -euo pipefail
build=$1 src=$2 db=$3
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" > /dev/null
cmake -S "$src/tests/runtime/consumer" -B "$prefix/consumer" -DCMAKE_PREFIX_PATH="$prefix" > /dev/null
cmake --build "$prefix/consumer" > /dev/null
LD_LIBRARY_PATH="$prefix/lib" "$prefix/consumer/consumer" "$db"
# pkg-config
PKG_CONFIG_PATH="$prefix/lib/pkgconfig" cc -std=c99 "$src/tests/runtime/c_api_test.c" -o "$prefix/pc_consumer" \
  $(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs gmp_runtime) -lm
LD_LIBRARY_PATH="$prefix/lib" "$prefix/pc_consumer" "$db"
# The installed library depends on no MPI, PETSc or SLEPc.
if ldd "$prefix/lib/libgmp_runtime.so" | grep -E 'libmpi|petsc|slepc'; then exit 1; fi
echo "install_test: find_package and pkg-config consumers work"
