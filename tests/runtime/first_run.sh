#!/usr/bin/env bash
# The README's C example: its block is examples/first_run.c to the byte (after the file's opening
# comment), and the program prints the w_mid that gmp-sim writes on its last row.
#   first_run.sh SOURCE_DIR EXAMPLE_BINARY GMP_SIM DATABASE
set -euo pipefail
src=$1 exe=$2 sim=$3 db=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
awk '/^```c$/{f=1;next} /^```$/{if(f){exit}} f' "$src/README.md" > "$work/readme.c"
awk 'f; /\*\/$/{f=1}' "$src/examples/first_run.c" > "$work/example.c"
diff -u "$work/readme.c" "$work/example.c" || { echo "README's C block differs from examples/first_run.c"; exit 1; }
cp "$db" "$work/crank.h5"
cd "$work"
got=$("$exe")
"$sim" crank.h5 -o rom.csv > /dev/null 2>&1
want=$(tail -n 1 rom.csv | awk -F, '{printf "t = %g s: w_mid = %.6g m", $1, $4}')
echo "example: $got"
echo "gmp-sim: $want"
[[ "$got" == "$want" ]]
