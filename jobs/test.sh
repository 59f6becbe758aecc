#!/usr/bin/env bash
# The whole test suite: installs what it needs, builds, and runs ctest.
#   bash jobs/test.sh [ctest arguments, e.g. -R Fom]
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_setup
cd "$GMP_BUILD"
ctest --output-on-failure -j"$GMP_CORES" "$@"
