#!/usr/bin/env bash
# Scale study: the slider beam with 30, 300, 3000 and 30000 elements (GMP_ELEMENTS overrides).
# For each size: the builder's time per grid point and peak memory per rank with -np 1, -np 2 and
# -np 2 --ranks-per-point 2 (GMP_SCALE_POINTS grid points, default 9); the full model's time per
# step (gmp-fom, a short --t-end) and the reduced model's (gmp-sim); the database size with and
# without /modes/psi. Prints a Markdown table, also written to results/scale/table.md.
#   bash jobs/scale_study.sh
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_setup

out=$GMP_ROOT/results/scale
mkdir -p "$out"
sizes=(${GMP_ELEMENTS:-30 300 3000 30000})
points=${GMP_SCALE_POINTS:-9}
base=$GMP_ROOT/inputs/slider_beam_1eig_1static.toml
table=$out/table.md
{
  echo "Machine: $(gmp_machine); mode set 1eig_1static; $points grid points."
  echo
  echo "| elements | DOFs | build np 1 [ms/point] | build np 2 [ms/point] | build np 2, K = 2 [ms/point] | peak memory per rank np 1 / np 2 / K = 2 [MB] | full step [µs] | reduced step [µs] | database with / without psi |"
  echo "|---|---|---|---|---|---|---|---|---|"
} > "$table"

for ne in "${sizes[@]}"; do
  input=$out/beam_$ne.toml
  sed "s/^elements = .*/elements = $ne/" "$base" > "$input"
  declare -A ms mem
  for layout in "1 1" "2 1" "2 2"; do
    set -- $layout
    log=$out/build_${ne}_np$1_k$2.log
    mpirun -np "$1" "$GMP_BUILD/bin/gmp-build" "$input" -o "$out/db_$ne.h5" --force --grid-points "$points" \
      --ranks-per-point "$2" > "$log" 2>&1 || { cat "$log"; exit 1; }
    wall=$(gmp_field "$log" 'wall time [0-9.]+')
    ms[$1$2]=$(awk -v w="$wall" -v n="$points" 'BEGIN {printf "%.1f", 1000 * w / n}')
    mem[$1$2]=$(gmp_field "$log" 'peak memory per rank [0-9.]+')
  done
  size_psi=$(stat -c %s "$out/db_$ne.h5")
  mpirun -np 2 "$GMP_BUILD/bin/gmp-build" "$input" -o "$out/db_${ne}_nopsi.h5" --force --grid-points "$points" --no-psi \
    > "$out/build_${ne}_nopsi.log" 2>&1
  size_nopsi=$(stat -c %s "$out/db_${ne}_nopsi.h5")
  # The full model: a few hundred steps (fewer for the large models).
  t_end=$(awk -v n="$ne" 'BEGIN {print (n >= 30000) ? 0.0004 : (n >= 3000) ? 0.002 : 0.01}')
  "$GMP_BUILD/bin/gmp-fom" "$input" -o "$out/fom_$ne.csv" --t-end "$t_end" 2> "$out/fom_$ne.log"
  steps=$(gmp_field "$out/fom_$ne.log" 'steps [0-9]+')
  fwall=$(gmp_field "$out/fom_$ne.log" 'wall time [0-9.]+')
  full_us=$(awk -v w="$fwall" -v s="$steps" 'BEGIN {printf "%.0f", 1e6 * w / s}')
  "$GMP_BUILD/bin/gmp-sim" "$out/db_$ne.h5" -o "$out/rom_$ne.csv" 2> "$out/rom_$ne.log"
  rom_us=$(gmp_field "$out/rom_$ne.log" '[0-9.]+ us per step')
  dofs=$(grep -oE '[0-9]+ DOFs' "$out/build_${ne}_nopsi.log" | grep -oE '[0-9]+')
  echo "| $ne | $dofs | ${ms[11]} | ${ms[21]} | ${ms[22]} | ${mem[11]} / ${mem[21]} / ${mem[22]} | $full_us | $rom_us | $((size_psi / 1024)) / $((size_nopsi / 1024)) KiB |" >> "$table"
  echo "scale_study: $ne elements done"
done
cat "$table"
