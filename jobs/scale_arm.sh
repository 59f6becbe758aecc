#!/usr/bin/env bash
# Scale study of the two-dimensional database: the two-link arm on its full (theta1,
# theta2) grid, G x G points (GMP_ARM_GRIDS, default "33 65"), with E elements per link
# (GMP_ARM_ELEMENTS, default "8 128 1024"). For each: gmp-build's wall time with -np 1 and -np 2
# (the speed-up; this machine has 2 cores), peak memory per rank, and the database's size with and
# without /modes/psi. Prints a Markdown table, also written to results/scale_arm/table.md.
# Large combinations take long on one machine (65 x 65 at 1024 elements: about an hour); a
# cluster runs them through jobs/slurm/.
#   bash jobs/scale_arm.sh
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_setup

out=$GMP_ROOT/results/scale_arm
mkdir -p "$out"
grids=(${GMP_ARM_GRIDS:-33 65})
elements=(${GMP_ARM_ELEMENTS:-8 128 1024})
table=$out/table.md
{
  echo "Machine: $(gmp_machine); the input's mode set (6 modes)."
  echo
  echo "| grid | elements per link | DOFs | build np 1 [s] | build np 2 [s] | speed-up | peak memory per rank np 1 / np 2 [MB] | database with / without psi [MiB] |"
  echo "|---|---|---|---|---|---|---|---|"
} > "$table"
for e in "${elements[@]}"; do
  input=$out/arm_$e.toml
  sed "s/^elements = .*/elements = $e/" "$GMP_ROOT/inputs/two_link_arm.toml" > "$input"
  for g in "${grids[@]}"; do
    set_grid="--set reduction.grid.theta1.invariant=false --set reduction.grid.theta1.grid_points=$((g - 1))
              --set reduction.grid.theta2.grid_points=$g"
    declare -A wall mem
    for np in 1 2; do
      log=$out/build_${g}_${e}_np$np.log
      # shellcheck disable=SC2086
      mpirun -np "$np" "$GMP_BUILD/bin/gmp-build" "$input" -o "$out/db_${g}_$e.h5" --force $set_grid > "$log" 2>&1 ||
        { cat "$log"; exit 1; }
      wall[$np]=$(gmp_field "$log" 'wall time [0-9.]+')
      mem[$np]=$(gmp_field "$log" 'peak memory per rank [0-9.]+')
    done
    size_psi=$(stat -c %s "$out/db_${g}_$e.h5")
    # shellcheck disable=SC2086
    mpirun -np 2 "$GMP_BUILD/bin/gmp-build" "$input" -o "$out/db_${g}_${e}_nopsi.h5" --force --no-psi $set_grid \
      > "$out/build_${g}_${e}_nopsi.log" 2>&1 || { cat "$out/build_${g}_${e}_nopsi.log"; exit 1; }
    size_nopsi=$(stat -c %s "$out/db_${g}_${e}_nopsi.h5")
    dofs=$(grep -oE '[0-9]+ DOFs' "$out/build_${g}_${e}_np2.log" | grep -oE '[0-9]+')
    points=$(grep -oE '[0-9]+ points:' "$out/build_${g}_${e}_np2.log" | grep -oE '[0-9]+')
    speedup=$(awk -v a="${wall[1]}" -v b="${wall[2]}" 'BEGIN {printf "%.2f", a / b}')
    echo "| $((g - 1)) x $g ($points) | $e | $dofs | ${wall[1]} | ${wall[2]} | $speedup | ${mem[1]} / ${mem[2]} | $(awk -v a="$size_psi" -v b="$size_nopsi" 'BEGIN {printf "%.1f / %.1f", a / 1048576, b / 1048576}') |" >> "$table"
    rm -f "$out/db_${g}_$e.h5" "$out/db_${g}_${e}_nopsi.h5"
    echo "scale_arm: ${g} x ${e} done"
  done
done
cat "$table"
