#!/usr/bin/env bash
# The mechanism cases with the full-order model (docs/cases.md): runs gmp-fom on
# slider_crank (C), slider_crank_motor (M), spin_up, two_link_arm (P) and two_link_arm_servo (S),
# the slider-crank's and spin-up's mesh and step studies, and writes PNG plots of each case's main
# outputs and a Markdown table of the convergence study to OUT_DIR.
#   bash jobs/mechanisms.sh [OUT_DIR]        (default results/mechanisms; about 3 minutes)
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_setup

out=${1:-$GMP_ROOT/results/mechanisms}
mkdir -p "$out"
fom() {  # fom NAME INPUT [--set ...]
  local name=$1 input=$2
  shift 2
  "$GMP_BUILD/bin/gmp-fom" "$GMP_ROOT/inputs/$input.toml" -o "$out/$name.csv" "$@" 2> "$out/$name.log" ||
    { cat "$out/$name.log"; exit 1; }
  echo "  $name: $(tail -n 1 "$out/$name.log" | sed 's/^ *//')"
}

# 1. Each case at its default mesh and step.
for c in slider_crank slider_crank_motor spin_up two_link_arm two_link_arm_servo; do fom "$c" "$c"; done

# 2. Studies: the slider-crank (cases C and M) on 4, 8, 16, 32 elements at h and at h/2 = 1e-5 s on 16;
# the spin-up on 4, 8, 16 elements and at h/2; the two-link arm (case P) on 4, 8, 16 and at h/2.
for n in 4 8 16 32; do fom "sc_n$n" slider_crank --set bodies.rod.elements=$n; done
fom sc_n16_h2 slider_crank --set bodies.rod.elements=16 --set integrator.step=1e-5
for n in 4 8 16 32; do fom "scm_n$n" slider_crank_motor --set bodies.rod.elements=$n; done
fom scm_n16_h2 slider_crank_motor --set bodies.rod.elements=16 --set integrator.step=1e-5
for n in 4 8 16; do fom "su_n$n" spin_up --set bodies.beam.elements=$n; done
fom su_n8_h2 spin_up --set integrator.step=5e-4
for n in 4 8 16; do fom "arm_n$n" two_link_arm --set bodies.link1.elements=$n --set bodies.link2.elements=$n; done
fom arm_n8_h2 two_link_arm --set integrator.step=5e-5

# 3. Plots and the table.
"$GMP_PYTHON" "$GMP_ROOT/jobs/mechanisms.py" "$out"
