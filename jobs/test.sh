#!/usr/bin/env bash
# The whole test suite: installs what it needs, builds, runs ctest, then jobs/test_embedding.sh.
#   bash jobs/test.sh [ctest arguments, e.g. -R Fom]
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_setup
cd "$GMP_BUILD"
ctest --output-on-failure -j"$GMP_CORES" "$@"
# Installing and embedding the runtime (runtime-only build, CMake and pkg-config consumers, shared
# and static), on a database of the fixture; with ctest arguments (a subset) it is left out.
if (($# == 0)); then bash "$GMP_ROOT/jobs/test_embedding.sh"; fi
