#!/usr/bin/env bash
# The cost of a reduced step on mechanism databases: builds the slider-crank with its coordinate
# imposed (case C) and free (case M, the motor) for 1, 2, 4, 8 and 16 modes (eigenmodes only, 16
# elements so that 17 constrained eigenpairs exist, the tangent prestress), and case M's own mode
# set (2 eigenmodes + 2 inertial, the modal prestress), then runs gmp-bench's mechanism/ benchmarks
# (one core, pinned with taskset when there is one, the inputs precomputed; five repetitions) and
# prints the median ns per step (this virtual machine's timings vary by up to 30 % between runs).
#   bash jobs/bench_mechanisms.sh [OUT_DIR]        (default results/bench_mechanisms)
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_setup

out=${1:-$GMP_ROOT/results/bench_mechanisms}
mkdir -p "$out"
for n in 1 2 4 8 16; do
  for case in imposed:slider_crank free:slider_crank_motor; do
    kind=${case%%:*} input=${case#*:}
    mpirun -np 2 "$GMP_BUILD/bin/gmp-build" "$GMP_ROOT/inputs/$input.toml" -o "$out/${kind}_$n.h5" --force \
      --set reduction.eigenmodes=$n --set reduction.inertial_static_modes=false --set bodies.rod.elements=16 \
      --set 'reduction.prestress="tangent"' > "$out/${kind}_$n.log" 2>&1 || { cat "$out/${kind}_$n.log"; exit 1; }
  done
done
mpirun -np 2 "$GMP_BUILD/bin/gmp-build" "$GMP_ROOT/inputs/slider_crank_motor.toml" -o "$out/modal_4.h5" --force \
  --set bodies.rod.elements=16 > "$out/modal_4.log" 2>&1 || { cat "$out/modal_4.log"; exit 1; }
pin=$(command -v taskset > /dev/null && [ "$(nproc)" -ge 2 ] && echo "taskset -c 1" || true)
$pin "$GMP_BUILD/bin/gmp-bench" --databases "$out" --benchmark_filter='mechanism/' --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true | tee "$out/bench.txt"
