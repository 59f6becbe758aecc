#!/usr/bin/env bash
# Fuzzing with libFuzzer (clang, ASan, UBSan): the input-file parser and the database loader.
# Replays the kept regression inputs (tests/fuzz/regressions/), then fuzzes each target for
# GMP_FUZZ_SECONDS (default 60) from a seed corpus of valid files: the shipped inputs, and the
# small databases of the test fixture (build/tests/db, made by jobs/test.sh; skipped if absent),
# version 1 and a version-2 mechanism (crank_few_np1).
# A crash fails the job and leaves the input in results/fuzz/ (keep it in regressions/). The seed
# is fixed (GMP_FUZZ_SEED, default 1) and the runs capped (GMP_FUZZ_RUNS) so that CI replays the
# same inputs; GMP_FUZZ_SEED=0 GMP_FUZZ_RUNS=-1 explores instead.
#   bash jobs/fuzz.sh
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
GMP_PACKAGES+=(clang libclang-rt-14-dev)
gmp_install_packages
seconds=${GMP_FUZZ_SECONDS:-60}
build=$GMP_ROOT/build-fuzz
out=$GMP_ROOT/results/fuzz
CC=clang CXX=clang++ cmake -S "$GMP_ROOT" -B "$build" -DGMP_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo > /dev/null
cmake --build "$build" -j"$GMP_CORES"
mkdir -p "$out/corpus_input" "$out/corpus_database"
cp "$GMP_ROOT"/inputs/*.toml "$out/corpus_input/"
for db in few_np1 few_split fixed_1 threshold crank_few_np1; do
  [[ -f $GMP_BUILD/tests/db/$db.h5 ]] && cp "$GMP_BUILD/tests/db/$db.h5" "$out/corpus_database/"
done
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export ASAN_OPTIONS=detect_leaks=1
export LSAN_OPTIONS=suppressions=$GMP_ROOT/tests/lsan.supp
for target in input database; do
  regressions=("$GMP_ROOT"/tests/fuzz/regressions/$target/[!.]*)
  if [[ -e ${regressions[0]} ]]; then
    "$build/bin/fuzz_$target" "${regressions[@]}" > "$out/regressions_$target.log" 2>&1 \
      || { cat "$out/regressions_$target.log"; exit 1; }
    echo "fuzz: $target: ${#regressions[@]} regression inputs pass"
  fi
  # A fixed seed: the same inputs every run, so that CI is reproducible (GMP_FUZZ_SEED=0: random).
  # With the fixed seed, a cap on the runs makes the job replay exactly a sequence checked before
  # (GMP_FUZZ_RUNS=-1 lifts it); the time limit still bounds a slow machine.
  runs=${GMP_FUZZ_RUNS:-$([[ $target == input ]] && echo 90000 || echo 6000)}
  "$build/bin/fuzz_$target" -seed="${GMP_FUZZ_SEED:-1}" -runs="$runs" -max_total_time="$seconds" -rss_limit_mb=4096 \
    -artifact_prefix="$out/crash_$target-" \
    "$out/corpus_$target" > "$out/fuzz_$target.log" 2>&1 || { tail -n 60 "$out/fuzz_$target.log"; exit 1; }
  echo "fuzz: $target: $(grep -E '^Done|#[0-9]+.*DONE' "$out/fuzz_$target.log" | tail -n 1)"
done
