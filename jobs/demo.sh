#!/usr/bin/env bash
# The main job, end to end on the default case (the slider beam of ../shared/cases/slider_beam.md):
# installs what it needs, builds, then for the paper's three mode sets builds the GMP database with
# mpirun -np 2, runs the reduced model (gmp-sim) and the full model (gmp-fom), and prints the
# validation table; the plots stay in the folder it names.
#   bash jobs/demo.sh
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
out=$here/../results/validation
bash "$here/validate.sh" "$out"
out=$(cd "$out" && pwd)
echo
echo "gmp demo: results in $out"
echo "  fom.csv, rom_<set>_<interp>.csv   tip displacement w(L, t), full and reduced"
echo "  <set>.h5                          GMP databases (h5ls -r to list one)"
echo "  <set>_tip.png, <set>_error.png    the paper's Figs. 4-9"
echo "  table.md                          the table above"
