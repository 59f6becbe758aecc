#!/usr/bin/env bash
# The two-link flexible arm (docs/cases.md) reduced against full: case
# P (two imposed joint angles) and case S (both joints free, driven by PD servos inside the step,
# and by the same servos in a host program through the C API: runtime/examples/host_servo.c).
# Builds each mode set's database with `mpirun -np 2 gmp-build` (theta1 invariant on theta2's grid,
# and the full (theta1, theta2) grid), runs gmp-sim and gmp-fom on the same input, and writes to
# OUT_DIR the Markdown tables of the errors (RMS and max, relative to the full model's RMS of each
# output) and PNG plots of reduced against full.
#   bash jobs/two_link_arm.sh [OUT_DIR]     (default results/two_link_arm; about a minute)
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_setup

out=${1:-$GMP_ROOT/results/two_link_arm}
mkdir -p "$out"
bin=$GMP_BUILD/bin
input=$GMP_ROOT/inputs/two_link_arm.toml
fail() { cat "$1"; exit 1; }
# A gentle move: 0.2 rad per joint in 2 s (the links deflect by 2 cm instead of 20).
gentle="--set coordinates.theta1.motion.amplitude=0.2 --set coordinates.theta2.motion.amplitude=0.2
        --set coordinates.theta1.motion.duration=2.0 --set coordinates.theta2.motion.duration=2.0"
rom() {  # rom NAME [--set reduction.KEY=VALUE ...]: database, then case P and the gentle move
  local name=$1
  shift
  mpirun -np 2 "$bin/gmp-build" "$input" -o "$out/$name.h5" --force "$@" > "$out/$name.build.log" 2>&1 ||
    fail "$out/$name.build.log"
  "$bin/gmp-sim" "$out/$name.h5" -o "$out/$name.csv" > "$out/$name.sim.log" 2>&1 || fail "$out/$name.sim.log"
  # shellcheck disable=SC2086
  "$bin/gmp-sim" "$out/$name.h5" -o "$out/${name}_gentle.csv" $gentle > "$out/$name.gentle.log" 2>&1 ||
    fail "$out/$name.gentle.log"
  echo "  $name: $(grep -h 'wrote' "$out/$name.build.log" | head -n 1)"
}

# 1. The full model, case P and the gentle move.
"$bin/gmp-fom" "$input" -o "$out/fom.csv" 2> "$out/fom.log" || fail "$out/fom.log"
# shellcheck disable=SC2086
"$bin/gmp-fom" "$input" -o "$out/fom_gentle.csv" $gentle 2> "$out/fom_gentle.log" || fail "$out/fom_gentle.log"

# 2. The input's reduction (2 eigenmodes + 4 inertial static modes, stress stiffening's stress part,
#    load stiffening, second-order outputs), then one ingredient at a time taken out or changed.
rom arm
rom arm_2d --set reduction.grid.theta1.invariant=false
rom arm_e1 --set reduction.eigenmodes=1
rom arm_e4 --set reduction.eigenmodes=4
rom arm_no_inertial --set reduction.inertial_static_modes=false --set reduction.eigenmodes=4
rom arm_no_load --set reduction.load_stiffening=false
# Without stress stiffening the second-order outputs would keep the inertial modes' geometric
# stiffness in their modal derivatives (mechanism_point.hpp), counting gravity's prestress twice
# (17 % on the gentle move): the prestress in the equations is compared with outputs linear in δ.
rom arm_no_stress --set reduction.stress_stiffening=false --set reduction.second_order_outputs=false
rom arm_linear_outputs --set reduction.second_order_outputs=false
rom arm_theta2_129 --set reduction.grid.theta2.grid_points=129

# 3. Case S: the servos in the step (the input's reduction, and 1 eigenmode), the full grid, and
#    the host's servo through the C interface (the database's gains 0, the torques from the host).
servo=$GMP_ROOT/inputs/two_link_arm_servo.toml
"$bin/gmp-fom" "$servo" -o "$out/servo_fom.csv" 2> "$out/servo_fom.log" || fail "$out/servo_fom.log"
# shellcheck disable=SC2086
"$bin/gmp-fom" "$servo" -o "$out/servo_fom_gentle.csv" $gentle 2> "$out/servo_fom_gentle.log" ||
  fail "$out/servo_fom_gentle.log"
input=$servo
rom servo
rom servo_e1 --set reduction.eigenmodes=1
rom servo_2d --set reduction.grid.theta1.invariant=false
rom servo_no_load --set reduction.load_stiffening=false
rom servo_no_stress --set reduction.stress_stiffening=false --set reduction.second_order_outputs=false
mpirun -np 2 "$bin/gmp-build" "$servo" -o "$out/servo_host.h5" --force --set coordinates.theta1.servo.kp=0 \
  --set coordinates.theta1.servo.kd=0 --set coordinates.theta2.servo.kp=0 --set coordinates.theta2.servo.kd=0 \
  > "$out/servo_host.build.log" 2>&1 || fail "$out/servo_host.build.log"
"$bin/gmp-host-servo" "$out/servo_host.h5" "$out/servo_host.csv" > "$out/servo_host.log" 2>&1 ||
  fail "$out/servo_host.log"

# 4. Tables and plots.
"$GMP_PYTHON" "$GMP_ROOT/jobs/two_link_arm.py" "$out"
