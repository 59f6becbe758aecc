#!/usr/bin/env bash
# The common code's and the runtime's tests under AddressSanitizer and UndefinedBehaviorSanitizer,
# in their own build folder (build-sanitize/). The tests' databases are those jobs/test.sh made
# when they are current; else the builder runs there to make them, with leak detection off (Open
# MPI's own allocations at exit are reported as leaks).
# The no-allocation test (which wraps malloc itself) and the install test are left to jobs/test.sh,
# and so are the mechanisms' convergence study (8 minutes under the sanitizers) and the three
# accuracy tests whose time is the full model's long runs (the two-link arm's cases P and S, 6 and
# 4 minutes, and the spin-up's stiffening, 4 minutes): the same code runs here in the shorter
# mechanism tests (the tensor engine imposed and free, the spin-up's database, gmp-fom's cases). The FMU's binary runs here too, loaded by the importer test;
# only its dependency check is left out (built with the sanitizers it needs their libraries).
#   bash jobs/test_sanitizers.sh
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_install_packages
build=$GMP_ROOT/build-sanitize
cmake -S "$GMP_ROOT" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGMP_SANITIZE=ON > /dev/null
cmake --build "$build" -j"$GMP_CORES" --target test_common test_reference test_runtime test_one_core test_builder_units c_api_test test_fmu \
  gmp-build gmp-fom gmp-sim gmp-host-servo gmp-fmu gmp_fmu
cd "$build"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$GMP_ROOT/tests/lsan.supp
# The tests' databases: those that jobs/test.sh's fixture made in build/ from this tree, when every
# one was made and no source of the builder, the inputs or the fixture changed since (the sanitized
# builder takes 6 minutes more to make them); else the fixture makes them here.
tests='HermiteBeam|Input|BadInput|GeneralizedAlpha|Fom|Mechanism|Kinematics|NullSpace|InertialStatic|Runtime|Interpolation|TensorGrid|SeveralCoordinates|GmpSim|OneCore|runtime_c_api|Fmu'
made=$GMP_BUILD/tests/db
setup=(-R "$tests|builder_databases")
if [[ -f $made/.complete ]] &&
  [[ -z $(find "$GMP_ROOT"/builder "$GMP_ROOT"/common "$GMP_ROOT"/inputs "$GMP_ROOT"/tests/builder \
    "$GMP_ROOT"/tests/runtime -newer "$made/.complete" -type f -print -quit) ]]; then
  echo "test_sanitizers: the databases of $made"
  mkdir -p tests/db
  rm -f tests/db/*.h5 tests/db/.complete
  cp -a "$made"/. tests/db/
  setup=(-R "$tests" -FS builder_dbs)
fi
ctest --output-on-failure -j"$GMP_CORES" "${setup[@]}" \
  -E 'MechanismConvergence|Fmu.BinaryNeeds|GmpSim.TheTwoLinkArmReducedAgainstItsFullModel|GmpSim.TheTwoLinkArmWithFreeJointsReducedAgainstItsFullModel|GmpSim.TheSpinUpNeedsItsStressStiffening'
