#!/usr/bin/env bash
# The main job, end to end on the default case (inputs/slider_beam_1eig_1static.toml):
# installs what it needs, builds, builds the GMP database with mpirun -np 2, runs the
# full-order reference simulation of the slider beam, and plots the tip response.
#   bash jobs/demo.sh [INPUT.toml]      results go to results/ (printed at the end)
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_setup

input=${1:-$GMP_ROOT/inputs/slider_beam_1eig_1static.toml}
out=$GMP_ROOT/results
mkdir -p "$out"

# 1. The GMP database, on two MPI ranks.
mpirun -np 2 "$GMP_BUILD/bin/gmp-build" "$input" -o "$out/database.h5" --force

# 2. Full-order reference: the index-3 DAE with generalized-alpha.
"$GMP_BUILD/bin/gmp-fom" "$input" -o "$out/fom.csv"

# 3. Plot of the tip displacement.
"$GMP_PYTHON" "$GMP_ROOT/jobs/plot_tip.py" "$out/tip_displacement.png" "$out/fom.csv:full model (DAE)"

echo
echo "gmp demo: results in $out"
echo "  $out/database.h5           GMP database (h5ls -r to list it)"
echo "  $out/fom.csv                 tip displacement w(L, t) of the full model"
echo "  $out/tip_displacement.png    its plot"
