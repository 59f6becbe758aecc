#!/usr/bin/env bash
# The main job, end to end: installs what it needs, builds, then
#  1. the slider beam (the default case, docs/cases.md): for the paper's three
#     mode sets, the GMP database with mpirun -np 2, the reduced model (gmp-sim) and the full
#     model (gmp-fom), and the validation table (jobs/validate.sh);
#  2. the mechanisms (docs/cases.md): every mode set of the
#     slider-crank, imposed (case C) and free under its motor (case M), and of the spin-up, the
#     same three steps, with the crank's grid refinement (uniform and adaptive) and GMP against a
#     fixed basis, their tables and plots, and the slider-crank for ParaView, as an animation and
#     as an FMU (jobs/reduced_mechanisms.sh);
#  3. the two-link arm (docs/cases.md, two rigid coordinates): case P and a
#     gentle move, theta1 invariant and on the full grid, its table and plot (jobs/two_link_arm.sh).
# The plots stay in the folders it names.
#   bash jobs/demo.sh        (about two minutes after the build)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
out=$here/../results/validation
mech=$here/../results/reduced_mechanisms
arm=$here/../results/two_link_arm
bash "$here/validate.sh" "$out"
bash "$here/reduced_mechanisms.sh" "$mech"
bash "$here/two_link_arm.sh" "$arm"
out=$(cd "$out" && pwd)
mech=$(cd "$mech" && pwd)
arm=$(cd "$arm" && pwd)
# The tables just measured, into the validation report's tables page, with the date and the machine.
source "$here/setup.sh"
tables=$here/../docs/validation-tables.md
{
  echo "# Validation tables"
  echo
  echo "Written by \`bash jobs/demo.sh\` on $(date -u +%Y-%m-%d) on $(gmp_machine) ($(uname -m),"
  echo "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')); do not edit by hand. What"
  echo "each table measures is explained in [validation.md](validation.md) and [cases.md](cases.md)."
  echo
  echo "## The slider beam (the paper's three mode sets)"
  echo
  cat "$out/table.md"
  echo
  echo "## The mechanisms: the slider-crank (cases C and M) and the spin-up"
  echo
  sed 's/^#/##/' "$mech/reduced_mechanisms.md"
  echo
  echo "## The two-link arm (two rigid coordinates)"
  echo
  sed 's/^#/##/' "$arm/tables.md"
} > "$tables.tmp"
mv "$tables.tmp" "$tables"
echo
echo "gmp demo: results in $out"
echo "  fom.csv, rom_<set>_<interp>.csv   tip displacement w(L, t), full and reduced"
echo "  <set>.h5                          GMP databases (h5ls -r to list one)"
echo "  <set>_tip.png, <set>_error.png    the paper's Figs. 4-9"
echo "  table.md                          the table above"
echo "and in $mech"
echo "  *_fom.csv, <case>_e<K>_i<inertial>_s<stiffening>[_fixed|_frozen].csv   full and reduced runs of each mode set"
echo "  crank_adapt<TOL>.csv                adaptive refinement of the crank's grid"
echo "  crank_rom_vs_fom.png, motor_rom_vs_fom.png, spin_rom_vs_fom.png, crank_refinement.png,"
echo "  crank_fixed_basis.png"
echo "  slider_crank.gif                  the slider-crank moving, full and reduced side by side"
echo "  crank_fom.pvd, crank_rom.pvd      the same for ParaView (paraview crank_fom.pvd)"
echo "  slider_crank_C.fmu                the reduced slider-crank as an FMI 3.0 co-simulation FMU"
echo "  reduced_mechanisms.md             the mechanism tables above"
echo "and in $arm (two rigid coordinates)"
echo "  fom.csv, arm*.csv, *_gentle.csv   the two-link arm's case P and a gentle move, full and reduced"
echo "  arm.h5, arm_2d.h5                 theta1 invariant on theta2's grid, and the full (theta1, theta2) grid"
echo "  tables.md, two_link_arm.png       the arm's tables above and its plot"
echo "and the tables, with the date and this machine, in docs/validation-tables.md"
