#!/usr/bin/env bash
# The paper's validation (Figs. 4-9) on the slider beam: builds the databases of the three mode
# sets with mpirun -np 2, runs gmp-sim (linear and cubic) and gmp-fom, and writes per mode set a
# plot of the tip displacement (full solid, reduced dashed) and of the error, plus a Markdown
# table of RMS and maximum errors and their split below/above 100 Hz.
#   bash jobs/validate.sh [OUT_DIR]        (default results/validation)
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_setup

out=${1:-$GMP_ROOT/results/validation}
mkdir -p "$out"
sets=(1eig 1eig_1static 2eig)

# 1. The full model once: the three inputs differ only in [reduction].
"$GMP_BUILD/bin/gmp-fom" "$GMP_ROOT/inputs/slider_beam_1eig.toml" -o "$out/fom.csv" 2> "$out/fom.log"
tail -n 1 "$out/fom.log"

# 2. Databases and reduced runs.
for s in "${sets[@]}"; do
  mpirun -np 2 "$GMP_BUILD/bin/gmp-build" "$GMP_ROOT/inputs/slider_beam_$s.toml" -o "$out/$s.h5" --force \
    > "$out/build_$s.log" 2>&1 || { cat "$out/build_$s.log"; exit 1; }
  grep -E "wall time" "$out/build_$s.log" | sed "s/^/  $s build: /"
  for interp in linear cubic; do
    "$GMP_BUILD/bin/gmp-sim" "$out/$s.h5" -o "$out/rom_${s}_$interp.csv" --interp "$interp" 2> "$out/sim_${s}_$interp.log"
  done
  grep -E "per step" "$out/sim_${s}_linear.log" | sed "s/^/  $s sim (linear): /"
done

# 3. Plots and the table.
"$GMP_PYTHON" "$GMP_ROOT/jobs/validate.py" "$out" "${sets[@]}"
