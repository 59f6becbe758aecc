#!/usr/bin/env bash
# examples/crank_motor.py prints the w_mid that gmp-sim writes on its last row, and writes its plot.
#   example_python.sh SOURCE_DIR GMP_SIM DATABASE        (PYTHONPATH holds the module gmp)
set -euo pipefail
src=$1 sim=$2 db=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$db" "$work/crank.h5"
cd "$work"
/usr/bin/python3 "$src/examples/crank_motor.py" crank.h5 crank.png > out.txt
got=$(sed -n 1p out.txt)
"$sim" crank.h5 -o rom.csv > /dev/null 2>&1
want=$(tail -n 1 rom.csv | awk -F, '{printf "t = %g s: w_mid = %.6g m", $1, $4}')
echo "example: $got"
echo "gmp-sim: $want"
[[ "$got" == "$want" ]]
[[ -s crank.png ]] || { echo "no plot written"; exit 1; }
