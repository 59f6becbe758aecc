#!/usr/bin/env bash
# ctest fixture: builds the databases the builder tests read, into the folder given as $1.
#   make_databases.sh OUT_DIR SOURCE_DIR BIN_DIR
set -euo pipefail
out=$1 src=$2 bin=$3
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# Under the sanitizer build (jobs/test_sanitizers.sh) Open MPI's allocations at exit read as leaks.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0}
mkdir -p "$out"
rm -rf "$out"/*.h5 "$out"/*.h5.partial "$out/.complete"
# The launcher and its flags up to the rank count, from FindMPI through ctest (GMP_MPIEXEC).
mpiexec=${GMP_MPIEXEC:-mpirun --oversubscribe --bind-to none -np}
run() { local np=$1; shift; $mpiexec "$np" "$bin/gmp-build" "$@" > "$out/last.log" 2>&1 || { cat "$out/last.log"; exit 1; }; }

# The paper's mode sets on the default grid.
run 2 "$src/inputs/slider_beam_2eig.toml" -o "$out/2eig.h5"
run 2 "$src/inputs/slider_beam_1eig_1static.toml" -o "$out/1eig_1static.h5"
run 2 "$src/inputs/slider_beam_1eig.toml" -o "$out/1eig.h5"

# Grid refinement of 1eig_1static (runtime tests): split at the element nodes (the default), and
# one plain grid.
for n in 11 51 201; do
  run 2 "$src/inputs/slider_beam_1eig_1static.toml" -o "$out/refine_$n.h5" --grid-points $n
done
run 2 "$src/inputs/slider_beam_1eig_1static.toml" -o "$out/plain_201.h5" --grid-points 201 --no-split-nodes

# The same with every element node split (a break at each jump of G1 and H), and a fine reference.
for n in 161 321 641 2561; do
  run 2 "$src/inputs/slider_beam_1eig_1static.toml" -o "$out/split_$n.h5" --grid-points $n --split-nodes
done

# The slider held fixed at theta = 0.20 (a point of the plain 11-point grid), k eigenmodes, no
# static mode.
for k in 1 2 4 8; do
  run 2 "$src/inputs/slider_beam_1eig.toml" -o "$out/fixed_$k.h5" --grid-points 11 --no-split-nodes \
    --set coordinates.theta.motion.amplitude=0.0 --set reduction.eigenmodes=$k
done

# Two eigenmodes and the static mode, on three partitions (reproducibility).
sed 's/^eigenmodes = 1 /eigenmodes = 2 /' "$src/inputs/slider_beam_1eig_1static.toml" > "$out/2eig_tip.toml"
grep -q '^eigenmodes = 2 ' "$out/2eig_tip.toml" || { echo "2eig_tip.toml: the eigenmodes line was not replaced"; exit 1; }
run 1 "$out/2eig_tip.toml" -o "$out/repro_np1.h5" --grid-points 41
run 2 "$out/2eig_tip.toml" -o "$out/repro_np2.h5" --grid-points 41
run 2 "$out/2eig_tip.toml" -o "$out/repro_np2_k2.h5" --grid-points 41 --ranks-per-point 2
# One rank per point with MUMPS, the factorization two ranks per point use.
run 1 "$out/2eig_tip.toml" -o "$out/repro_np1_mumps.h5" --grid-points 41 \
  -- -st_pc_factor_mat_solver_type mumps -static_pc_factor_mat_solver_type mumps
# Adaptive refinement of the same from 11 points (every element node split).
run 2 "$out/2eig_tip.toml" -o "$out/adaptive.h5" --grid-points 11 --refine-tol 1e-4
# The same on a fine grid, for the convergence of differences of Psi to G1.
run 2 "$out/2eig_tip.toml" -o "$out/fine.h5" --grid-points 1001
# More ranks than points: one of three groups has nothing to do (a plain grid of two points).
run 1 "$out/2eig_tip.toml" -o "$out/few_np1.h5" --grid-points 2 --no-split-nodes
run 3 "$out/2eig_tip.toml" -o "$out/few_np3.h5" --grid-points 2 --no-split-nodes
# Two points split at the six nodes, without Psi: a small non-uniform seed for the database fuzzer.
run 2 "$out/2eig_tip.toml" -o "$out/few_split.h5" --grid-points 2 --split-nodes --no-psi

# The paper's threshold rule: every loaded mode below 900 Hz somewhere on the grid (two modes:
# the second loaded mode is at 710 Hz at theta = 0.15 and above 900 Hz at 0.175).
sed 's/^eigenmodes = 2 .*/eigen_frequency_max = 900.0/' "$src/inputs/slider_beam_2eig.toml" > "$out/threshold.toml"
grep -q '^eigen_frequency_max = 900.0$' "$out/threshold.toml" || { echo "threshold.toml: the eigenmodes line was not replaced"; exit 1; }
run 2 "$out/threshold.toml" -o "$out/threshold.h5"

# A grid whose range contains theta = L/2 (a node where both parts have equal frequencies).
sed -e 's/^points = { guide = \[0.20, 0.0\] }/points = { guide = [0.265, 0.0] }/' -e 's/initial = 0.20,/initial = 0.265,/' \
    -e 's/^range = \[0.15, 0.25\]/range = [0.22, 0.31]/' "$src/inputs/slider_beam_2eig.toml" > "$out/half.toml"
[ "$(grep -c '0.265\|0.22, 0.31' "$out/half.toml")" = 3 ] || { echo "half.toml: the guide, motion or range line was not replaced"; exit 1; }
run 2 "$out/half.toml" -o "$out/half.h5"
# The most modes a database holds (16), at 300 elements: high modes of the two sides lie closer
# than the veering gap without mixing (this once stopped the build with "does not separate").
# A plain grid: split at the nodes, it would hold points where two of the high modes are within
# 1e-3 (eigenmodes 11 and 12 at θ = 0.1855), which gmp-build refuses for mechanisms.
run 2 "$src/inputs/slider_beam_2eig.toml" -o "$out/many_modes.h5" --grid-points 11 --no-split-nodes \
  --set bodies.beam.elements=300 --set reduction.eigenmodes=16

# The slider beam split at the element nodes inside its range, from 11 points (a break at each kink
# of G1 and H).
run 2 "$src/inputs/slider_beam_2eig.toml" -o "$out/slider_beam_split.h5" --grid-points 11 --split-nodes
# The paper's threshold rule on the crank: every eigenmode below 2850 Hz somewhere on the turn (the
# fourth, the rod's stretching, lies between 2805 and 2880 Hz), the lowest ones (no participation).
sed 's/^eigenmodes = 2$/eigen_frequency_max = 2850.0\nparticipation = "none"/' "$src/inputs/slider_crank.toml" > "$out/crank_threshold.toml"
grep -q '^eigen_frequency_max = 2850.0$' "$out/crank_threshold.toml" || { echo "crank_threshold.toml: the eigenmodes line was not replaced"; exit 1; }
run 2 "$out/crank_threshold.toml" -o "$out/crank_threshold.h5"
# The slider-crank over one turn of the crank, on two partitions.
run 1 "$src/inputs/slider_crank.toml" -o "$out/crank_np1.h5"
run 2 "$src/inputs/slider_crank.toml" -o "$out/crank_np2.h5"
# Two points a half turn apart: each reached on the initial pose's branch; three ranks leave a block empty.
run 1 "$src/inputs/slider_crank.toml" -o "$out/crank_few_np1.h5" --grid-points 2
run 3 "$src/inputs/slider_crank.toml" -o "$out/crank_few_np3.h5" --grid-points 2
# Adaptive refinement of the crank from 16 points (on two partitions: the midpoints' blocks and
# the alignment of their modes with neighbours held elsewhere), and a uniform 256-point grid
# against which the refined one's interpolation is checked.
run 1 "$src/inputs/slider_crank.toml" -o "$out/crank_refined_np1.h5" --grid-points 16 --refine-tol 1e-2
run 2 "$src/inputs/slider_crank.toml" -o "$out/crank_refined_np2.h5" --grid-points 16 --refine-tol 1e-2
run 2 "$src/inputs/slider_crank.toml" -o "$out/crank_256.h5" --grid-points 256
# Case M: the crank free under its motor (the runtime integrates theta with the modes), with the
# input's modal prestress, and with the tangent one.
run 2 "$src/inputs/slider_crank_motor.toml" -o "$out/crank_motor.h5"
run 2 "$src/inputs/slider_crank_motor.toml" -o "$out/crank_motor_tangent.h5" --set 'reduction.prestress="tangent"'
# The same with the motor's torque 0: a host gives it (gmp_set_force_gradient's test).
run 2 "$src/inputs/slider_crank_motor.toml" -o "$out/crank_motor_off.h5" --set coordinates.phi1.motor.stall_torque=0
# A free mechanism that keeps its energy: case M with the motor replaced by an undamped spring on
# the crank (rest 3 rad: it swings through 6 rad), rho_inf = 1, and an energy output; 64 and 256
# points.
sed -e 's/^motor = { stall_torque = 10.0, no_load_speed = 150.0 }/spring_damper = { stiffness = 10.0, damping = 0.0, rest = 3.0 }/' \
    -e 's/^rho_inf = 0.9/rho_inf = 1.0/' "$src/inputs/slider_crank_motor.toml" > "$out/crank_spring.toml"
printf '\n[[outputs]]\nname = "energy"\nkind = "energy"\n' >> "$out/crank_spring.toml"
grep -q '^spring_damper = ' "$out/crank_spring.toml" || { echo "crank_spring.toml: the motor line was not replaced"; exit 1; }
run 2 "$out/crank_spring.toml" -o "$out/crank_spring.h5"
# The free crank under its motor and on its spring without stress stiffening (the one-core test).
run 2 "$src/inputs/slider_crank_motor.toml" -o "$out/crank_motor_plain.h5" --set reduction.stress_stiffening=false \
  --set 'reduction.prestress="tangent"'
run 2 "$out/crank_spring.toml" -o "$out/crank_spring_plain.h5" --set reduction.stress_stiffening=false \
  --set 'reduction.prestress="tangent"'
run 2 "$out/crank_spring.toml" -o "$out/crank_spring_256.h5" --grid-points 256
# Case C and the spring with the other prestress: case C carried by the modal amplitudes (case M's
# and the spring's default, prestress = "modal"), the spring with the tangent prestress.
run 2 "$src/inputs/slider_crank.toml" -o "$out/crank_modal.h5" --set 'reduction.prestress="modal"'
run 2 "$out/crank_spring.toml" -o "$out/crank_spring_tangent.h5" --set 'reduction.prestress="tangent"'
# External loads: case C with gravity and a transverse push at the rod's middle (a smoothed step
# to 20 N), and case M with a constant 30 N load on the block against its motion (a piston).
cp "$src/inputs/slider_crank.toml" "$out/crank_loaded.toml"
printf '\n[model]\ngravity = [0.0, -9.81]\n\n[[loads]]\nname = "push"\ntype = "force"\nframe = "rod.mid"\nforce = [0.0, -20.0]\nhistory = { kind = "smoothed_step", amplitude = 1.0, duration = 0.02 }\n' >> "$out/crank_loaded.toml"
run 2 "$out/crank_loaded.toml" -o "$out/crank_loaded.h5"
# The same with load stiffening (gravity's and the push's prestress), and the loaded motor with it
# (refused by the runtime: a free coordinate's theta equation would need its slope).
sed '/^\[reduction\]/a load_stiffening = true' "$out/crank_loaded.toml" > "$out/crank_loaded_stiff.toml"
grep -q '^load_stiffening = true' "$out/crank_loaded_stiff.toml" || { echo "crank_loaded_stiff.toml: not edited"; exit 1; }
run 2 "$out/crank_loaded_stiff.toml" -o "$out/crank_loaded_stiff.h5"
cp "$src/inputs/slider_crank_motor.toml" "$out/motor_loaded.toml"
printf '\n[[loads]]\nname = "piston"\ntype = "force"\nframe = "block"\nforce = [-30.0, 0.0]\n' >> "$out/motor_loaded.toml"
run 2 "$out/motor_loaded.toml" -o "$out/motor_loaded.h5"
sed '/^\[reduction\]/a load_stiffening = true' "$out/motor_loaded.toml" > "$out/motor_loaded_stiff.toml"
run 2 "$out/motor_loaded_stiff.toml" -o "$out/motor_loaded_stiff.h5"
# The paper's static modes: a push at the rod's quarter (a smoothed step to 20 N over 0.05 s),
# with w_q the deflection there; one eigenmode, with and without the push's static mode. Once
# with the crank held at 0 (the response is quasi-static), once turning as in case C.
held_push() {
  printf '\n[[outputs]]\nname = "w_q"\nkind = "chord_deflection"\npoint = "rod@0.075"\nchord = ["rod.start", "rod.end"]\n'
  printf '\n[[loads]]\nname = "push"\ntype = "force"\nframe = "rod@0.075"\nforce = [0.0, -20.0]\n'
  printf 'history = { kind = "smoothed_step", amplitude = 1.0, duration = 0.05 }\n'
}
{ cat "$src/inputs/slider_crank.toml"; held_push; } > "$out/crank_push.toml"
sed 's/^motion = .*/motion = { kind = "constant", initial = 0.0 }/' "$out/crank_push.toml" > "$out/crank_held_push.toml"
grep -q 'kind = "constant", initial = 0.0' "$out/crank_held_push.toml" || { echo "crank_held_push.toml: the motion line was not replaced"; exit 1; }
for c in crank_push crank_held_push; do
  run 2 "$out/$c.toml" -o "$out/${c}_eig.h5" --set reduction.eigenmodes=1 --set reduction.inertial_static_modes=false
  run 2 "$out/$c.toml" -o "$out/${c}_static.h5" --set reduction.eigenmodes=1 --set reduction.inertial_static_modes=false \
    --set 'reduction.static_loads=["push"]'
done
# Case C with the outputs' second order in the modal amplitudes (the rod's foreshortening on x_B),
# with the stiffening's stress part alone; that stiffening with outputs linear in δ; and the
# default stiffening (the whole dK[u]) with second-order outputs.
run 2 "$src/inputs/slider_crank.toml" -o "$out/crank_second_order.h5" --set reduction.second_order_outputs=true \
  --set 'reduction.prestress="stress"'
run 2 "$src/inputs/slider_crank.toml" -o "$out/crank_stress.h5" --set 'reduction.prestress="stress"'
run 2 "$src/inputs/slider_crank.toml" -o "$out/crank_second_order_tangent.h5" --set reduction.second_order_outputs=true
# The spin-up with its stress stiffening (the input's default), and without it.
run 2 "$src/inputs/spin_up.toml" -o "$out/spin_up.h5"
run 2 "$src/inputs/spin_up.toml" -o "$out/spin_up_unstiffened.h5" --set reduction.stress_stiffening=false
# The spin-up with the inertial static modes (its centrifugal stretch) and second-order outputs,
# with the stiffening's stress part alone (docs/validation.md, "Reduced against full": with the whole dK[u]
# this set's tip_u is 0.19, not traced).
run 2 "$src/inputs/spin_up.toml" -o "$out/spin_up_inertial.h5" --set reduction.inertial_static_modes=true \
  --set 'reduction.prestress="stress"'
# GMP against a fixed basis: the modes of the initial configuration kept, carried by the bodies'
# rotations or frozen in the world frame.
run 2 "$src/inputs/spin_up.toml" -o "$out/spin_up_fixed.h5" --set 'reduction.basis="fixed"'
run 2 "$src/inputs/slider_crank.toml" -o "$out/crank_fixed.h5" --set 'reduction.basis="fixed"'
run 2 "$src/inputs/slider_crank.toml" -o "$out/crank_frozen.h5" --set 'reduction.basis="frozen"'
# The two-link arm (case P): theta1 invariant (3 samples) on theta2's grid, the full (theta1,
# theta2) grid, and without the load stiffening; a small full grid on 1 and 2 ranks (bit-identical).
run 2 "$src/inputs/two_link_arm.toml" -o "$out/arm.h5"
run 2 "$src/inputs/two_link_arm.toml" -o "$out/arm_2d.h5" --set reduction.grid.theta1.invariant=false
run 2 "$src/inputs/two_link_arm.toml" -o "$out/arm_unloaded.h5" --set reduction.load_stiffening=false
run 2 "$src/inputs/two_link_arm.toml" -o "$out/arm_stiff.h5" --set bodies.link1.youngs_modulus=7e13 \
  --set bodies.link2.youngs_modulus=7e13
# Case S (both joints free, PD servos in the step), the same with links 1000 times stiffer (the
# rigid arm: the θ equations against the full model's), with the servos' gains 0 (the host
# computes the torques: runtime/examples/host_servo.c), without the inertial prestress;
# and a conservative free arm (no gravity, undamped springs): its energy.
run 2 "$src/inputs/two_link_arm_servo.toml" -o "$out/arm_servo.h5"
run 2 "$src/inputs/two_link_arm_servo.toml" -o "$out/arm_servo_stiff.h5" --set bodies.link1.youngs_modulus=7e13 \
  --set bodies.link2.youngs_modulus=7e13
run 2 "$src/inputs/two_link_arm_servo.toml" -o "$out/arm_servo_host.h5" --set coordinates.theta1.servo.kp=0 \
  --set coordinates.theta1.servo.kd=0 --set coordinates.theta2.servo.kp=0 --set coordinates.theta2.servo.kd=0
run 2 "$src/inputs/two_link_arm_servo.toml" -o "$out/arm_servo_plain.h5" --set reduction.stress_stiffening=false \
  --set reduction.second_order_outputs=false
run 2 "$src/tests/runtime/free_arm_energy.toml" -o "$out/free_arm_energy.h5"
# One joint imposed, one free.
run 2 "$src/tests/runtime/arm_mixed.toml" -o "$out/arm_mixed.h5"
small="--set reduction.grid.theta1.invariant=false --set reduction.grid.theta1.grid_points=6 --set reduction.grid.theta2.grid_points=7"
run 1 "$src/inputs/two_link_arm.toml" -o "$out/arm_small_np1.h5" $small
run 2 "$src/inputs/two_link_arm.toml" -o "$out/arm_small_np2.h5" $small
touch "$out/.complete"  # every database made (jobs/test_sanitizers.sh may reuse them)
echo "databases in $out"
