#!/usr/bin/env bash
# Database refinement study: what the grid costs and what it buys.
# For each input (default: the paper's three mode sets) builds databases on uniform grids of
# 11, 21, 41, 81, 161, 321, 641 points (GMP_GRIDS overrides the list), plain (--no-split-nodes) and
# split at the element nodes (the default), and adaptive ones (GMP_TOLS, default 1e-3 3e-4 1e-4 3e-5, from 11
# points, split at the nodes), runs gmp-sim with each interpolation, compares with gmp-fom and
# with a 6401-point reference database split at the nodes, and writes a table (errors, database
# size, build time, cost per step), the points each kind of grid needs for a given error, and
# log-log plots of error against grid points.
#   bash jobs/refinement_study.sh [INPUT.toml ...]     results in results/refinement/
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_setup

out=$GMP_ROOT/results/refinement
mkdir -p "$out"
inputs=("$@")
((${#inputs[@]})) || inputs=("$GMP_ROOT"/inputs/slider_beam_{1eig,1eig_1static,2eig}.toml)
grids=(${GMP_GRIDS:-11 21 41 81 161 321 641})
tols=(${GMP_TOLS:-1e-3 3e-4 1e-4 3e-5})
rows=$out/runs.csv
echo "set,grid,points,interp,db_bytes,build_s,us_per_step,rom_csv,fom_csv,ref_csv" > "$rows"

build() {  # build NAME INPUT ARGS...: database, then one gmp-sim run per interpolation
  local name=$1 input=$2 set=$3; shift 3
  mpirun -np 2 "$GMP_BUILD/bin/gmp-build" "$input" -o "$out/$name.h5" --force "$@" > "$out/$name.build.log" 2>&1 \
    || { cat "$out/$name.build.log"; exit 1; }
  local points seconds
  points=$(grep -oE 'wrote .* \(([0-9]+) points' "$out/$name.build.log" | grep -oE '[0-9]+ points' | grep -oE '[0-9]+')
  seconds=$(grep -oE 'wall time [0-9.]+' "$out/$name.build.log" | grep -oE '[0-9.]+$')
  for interp in linear cubic; do
    "$GMP_BUILD/bin/gmp-sim" "$out/$name.h5" -o "$out/$name.$interp.csv" --interp "$interp" 2> "$out/$name.$interp.log"
    local us
    us=$(grep -oE '[0-9.]+ us per step' "$out/$name.$interp.log" | grep -oE '^[0-9.]+')
    echo "$set,${grid_label},$points,$interp,$(stat -c %s "$out/$name.h5"),$seconds,$us,$out/$name.$interp.csv,$out/$set.fom.csv,$out/$set.ref.cubic.csv" >> "$rows"
  done
}

for input in "${inputs[@]}"; do
  set=$(basename "$input" .toml)
  set=${set#slider_beam_}
  echo "refinement_study: $set"
  "$GMP_BUILD/bin/gmp-fom" "$input" -o "$out/$set.fom.csv" 2> "$out/$set.fom.log"
  grid_label=reference
  build "$set.ref" "$input" "$set" --grid-points 6401 --split-nodes
  for n in "${grids[@]}"; do
    grid_label="uniform"
    build "$set.u$n" "$input" "$set" --grid-points "$n" --no-split-nodes
    grid_label="uniform split"
    build "$set.s$n" "$input" "$set" --grid-points "$n" --split-nodes
  done
  for tol in "${tols[@]}"; do
    grid_label="adaptive $tol"
    build "$set.a$tol" "$input" "$set" --grid-points 11 --refine-tol "$tol" --max-points 4000
  done
done
"$GMP_PYTHON" "$GMP_ROOT/jobs/refinement_study.py" "$rows" "$out"
