#!/usr/bin/env bash
# GMP on the mechanism cases, reduced against full: builds each mode set's database
# with `mpirun -np 2 gmp-build`, runs gmp-sim and gmp-fom on the same input, and writes to OUT_DIR
# the Markdown tables of the RMS and max errors (relative to the full model's RMS of each output),
# the slider-crank's grid refinement, and PNG plots of reduced against full; then the slider-crank
# for ParaView (full and reduced), its animation (GIF) and its FMU.
#   bash jobs/reduced_mechanisms.sh [OUT_DIR]     (default results/reduced_mechanisms; about a minute)
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
gmp_setup

out=${1:-$GMP_ROOT/results/reduced_mechanisms}
mkdir -p "$out"
bin=$GMP_BUILD/bin
fail() { cat "$1"; exit 1; }
fom() {  # fom NAME INPUT
  "$bin/gmp-fom" "$GMP_ROOT/inputs/$2.toml" -o "$out/$1_fom.csv" 2> "$out/$1_fom.log" || fail "$out/$1_fom.log"
}
rom() {  # rom NAME INPUT [--set reduction.KEY=VALUE ...]: database, then the reduced run
  local name=$1 input=$2
  shift 2
  mpirun -np 2 "$bin/gmp-build" "$GMP_ROOT/inputs/$input.toml" -o "$out/$name.h5" --force "$@" \
    > "$out/$name.build.log" 2>&1 || fail "$out/$name.build.log"
  # A diverging model (no stress stiffening on the spin-up) fails: its log says where.
  "$bin/gmp-sim" "$out/$name.h5" -o "$out/$name.csv" > "$out/$name.sim.log" 2>&1 || rm -f "$out/$name.csv"
  echo "  $name: $(grep -h 'wrote\|error' "$out/$name.build.log" "$out/$name.sim.log" | tail -n 1)"
}
set_of() {  # set_of EIG INERTIAL STIFFENING [POINTS]: the --set flags of a mode set
  # Without the inertial modes or the stiffening, the tangent prestress: case M's input has the
  # modal one, which needs both (the other inputs have the tangent one already).
  echo "--set reduction.eigenmodes=$1 --set reduction.inertial_static_modes=$2 --set reduction.stress_stiffening=$3" \
       "${4:+--set reduction.grid_points=$4}" \
       "$([ "$2" = true ] && [ "$3" = true ] || echo '--set reduction.prestress="tangent"')"
}

# 1. Slider-crank case C: 1, 2, 4 eigenmodes, with and without the inertial static modes, with
#    and without stress stiffening, on the default 64 points; then the grid (2 eigenmodes + 2
#    inertial + stiffening) from 16 to 512 points, uniform and refined adaptively.
fom crank slider_crank
for k in 1 2 4; do
  for i in true false; do
    for s in true false; do
      # shellcheck disable=SC2046
      rom "crank_e${k}_i${i}_s${s}" slider_crank $(set_of $k $i $s)
    done
  done
done
for n in 16 32 128 256 512; do
  # shellcheck disable=SC2046
  rom "crank_grid$n" slider_crank $(set_of 2 true true $n)
done
# Second-order outputs (the modal derivatives' ½ δᵀ Y2 δ) on three of those mode sets.
for ki in 2:true 2:false 4:true; do
  # shellcheck disable=SC2046
  rom "crank_e${ki%%:*}_i${ki#*:}_strue_o2" slider_crank $(set_of "${ki%%:*}" "${ki#*:}" true) \
    --set reduction.second_order_outputs=true
done
# The stiffening's stress part alone (prestress = "stress": Kσ[u], no prestress force), against
# the default whole dK[u] with its force.
for ki in 2:true 4:true 4:false; do
  # shellcheck disable=SC2046
  rom "crank_e${ki%%:*}_i${ki#*:}_strue_ps" slider_crank $(set_of "${ki%%:*}" "${ki#*:}" true) \
    --set 'reduction.prestress="stress"'
done
cp "$out/crank_e2_itrue_strue.h5" "$out/crank_grid64.h5"
for tol in 3e-2 1e-2 3e-3 1e-3; do  # adaptive refinement from 16 points (gmp-build --refine-tol)
  # shellcheck disable=SC2046
  rom "crank_adapt$tol" slider_crank $(set_of 2 true true 16) --refine-tol $tol
done
for n in 16 32 64 128 256 512; do  # the same databases, interpolated by cubic Hermite polynomials
  "$bin/gmp-sim" "$out/crank_grid$n.h5" -o "$out/crank_grid${n}_cubic.csv" --interp cubic > "$out/crank_grid${n}_cubic.log" 2>&1 ||
    fail "$out/crank_grid${n}_cubic.log"
done

# 2. Slider-crank case M (the crank free under its motor): the same mode sets with stiffening (the
#    input's modal prestress with the inertial modes, the tangent one without), and the default
#    without it.
fom motor slider_crank_motor
for k in 1 2 4; do
  for i in true false; do
    # shellcheck disable=SC2046
    rom "motor_e${k}_i${i}_strue" slider_crank_motor $(set_of $k $i true)
  done
done
# shellcheck disable=SC2046
rom motor_e2_itrue_sfalse slider_crank_motor $(set_of 2 true false)
for ki in 2:true 4:true 4:false; do
  # shellcheck disable=SC2046
  rom "motor_e${ki%%:*}_i${ki#*:}_strue_ps" slider_crank_motor $(set_of "${ki%%:*}" "${ki#*:}" true) \
    --set 'reduction.prestress="stress"'
done
# The prestress carried by the modal amplitudes (docs/theory.md, "The modal prestress"; case M's input
# has it) on C and on the spin-up with its inertial modes (which diverges with it); M with the
# tangent prestress of the other inputs.
for k in 1 2 4; do
  rom "crank_e${k}_itrue_strue_modal" slider_crank --set reduction.eigenmodes=$k --set 'reduction.prestress="modal"'
done
rom motor_e2_itrue_strue_tangent slider_crank_motor --set 'reduction.prestress="tangent"'
rom spin_e2_itrue_strue_modal spin_up --set reduction.inertial_static_modes=true --set 'reduction.prestress="modal"'
# The crank's free vibration: case C started in 0.01 s instead of 0.05 s, full and reduced.
"$bin/gmp-fom" "$GMP_ROOT/inputs/slider_crank.toml" -o "$out/fast_fom.csv" --set coordinates.phi1.motion.duration=0.01 \
  2> "$out/fast_fom.log" || fail "$out/fast_fom.log"
"$bin/gmp-sim" "$out/crank_e2_itrue_strue.h5" -o "$out/fast_e2_itrue_strue.csv" --set coordinates.phi1.motion.duration=0.01 \
  > "$out/fast.log" 2>&1 || fail "$out/fast.log"
"$bin/gmp-sim" "$out/crank_e2_itrue_strue_ps.h5" -o "$out/fast_e2_itrue_strue_ps.csv" \
  --set coordinates.phi1.motion.duration=0.01 > "$out/fast_ps.log" 2>&1 || fail "$out/fast_ps.log"

# 3. Spin-up: 1, 2, 4 eigenmodes (and 2 and 4 with the inertial static modes), with and without
#    stress stiffening, second-order outputs (the input's default); and the default with outputs
#    linear in the modal amplitudes.
fom spin spin_up
for k in 1 2 4; do
  for s in true false; do
    # shellcheck disable=SC2046
    rom "spin_e${k}_ifalse_s${s}" spin_up $(set_of $k false $s)
  done
done
# shellcheck disable=SC2046
rom spin_e2_itrue_strue spin_up $(set_of 2 true true)
# shellcheck disable=SC2046
rom spin_e4_itrue_strue spin_up $(set_of 4 true true)
for ki in 2:false 2:true; do
  # shellcheck disable=SC2046
  rom "spin_e${ki%%:*}_i${ki#*:}_strue_ps" spin_up $(set_of "${ki%%:*}" "${ki#*:}" true) --set 'reduction.prestress="stress"'
done
# shellcheck disable=SC2046
rom spin_e2_ifalse_strue_o1 spin_up $(set_of 2 false true) --set reduction.second_order_outputs=false

# 4. GMP against a fixed basis, on the default mode sets: the modes of the initial configuration
#    kept for the whole motion, carried by the bodies' rotations ("fixed", a body-level reduction)
#    or frozen in the world frame ("frozen").
for b in fixed frozen; do
  rom "crank_e2_itrue_strue_$b" slider_crank --set "reduction.basis=\"$b\""
  rom "motor_e2_itrue_strue_$b" slider_crank_motor --set "reduction.basis=\"$b\""
  rom "spin_e2_ifalse_strue_$b" spin_up --set "reduction.basis=\"$b\""
done

# 5. The slider-crank moving (case C, 2 eigenmodes + 2 inertial static modes): the ParaView series
#    of the full and the reduced model (crank_fom.pvd, crank_rom.pvd), an animation of both side by
#    side (slider_crank.gif), and the database as an FMI 3.0 co-simulation FMU (slider_crank_C.fmu).
"$bin/gmp-fom" "$GMP_ROOT/inputs/slider_crank.toml" -o "$out/anim_fom.csv" --paraview "$out/crank_fom.pvd" --frames 75 \
  2> "$out/anim_fom.log" || fail "$out/anim_fom.log"
"$bin/gmp-sim" "$out/crank_e2_itrue_strue.h5" -o "$out/anim_rom.csv" --paraview "$out/crank_rom.pvd" --frames 75 \
  > "$out/anim_rom.log" 2>&1 || fail "$out/anim_rom.log"
"$GMP_PYTHON" "$GMP_ROOT/jobs/animate_mechanism.py" "$out/crank_fom.pvd" "$out/crank_rom.pvd" "$out/slider_crank.gif" \
  --title "slider-crank, case C" > "$out/anim.log" 2>&1 || fail "$out/anim.log"
echo "  $(cat "$out/anim.log")"
"$bin/gmp-fmu" "$out/crank_e2_itrue_strue.h5" -o "$out/slider_crank_C.fmu" > "$out/fmu.log" 2>&1 || fail "$out/fmu.log"
echo "  $(cat "$out/fmu.log")"

# 6. Tables and plots.
"$GMP_PYTHON" "$GMP_ROOT/jobs/reduced_mechanisms.py" "$out"
