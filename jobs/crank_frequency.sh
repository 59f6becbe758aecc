#!/usr/bin/env bash
# The slider-crank rod's bending frequency at rest and at 150 rad/s: gmp-fom, gmp-sim (four mode
# sets) and an independent chain of point masses (jobs/chain_model.py) on case C, from the free
# vibration that a fast start leaves (jobs/crank_frequency.py says how it is measured). Writes
# results/crank_frequency.md (the table in docs/validation.md, "A free coordinate (case M)") and
# results/crank_frequency.png.
#   bash jobs/crank_frequency.sh     (about two and a half minutes)
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_setup
GMP_BIN_DIR=$GMP_BUILD/bin "$GMP_PYTHON" "$GMP_ROOT/jobs/crank_frequency.py"
